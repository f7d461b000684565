#include "common.hpp"
namespace anemone::cli {
void addViewCommand(CLI::App&) {}
}  // namespace anemone::cli
