#include "common.hpp"
namespace anemone::cli {
void addExportCommand(CLI::App&) {}
}
