// The `anemone` command: check, field, simulate, bench, and render, view, export.
#include <fmt/format.h>

#include <exception>
#include <iostream>
#include <new>
#include <system_error>

#include "common.hpp"
#include "outputs.hpp"

int main(int argc, char** argv) {
    CLI::App app{
        "anemone: fibers (sea-anemone tentacles, seagrass) animated by a field of "
        "key-framed singularities"};
    anemone::cli::installTemporaryCleanup();
    app.require_subcommand(1);
    app.set_version_flag("--version", "anemone 0.1.0");
    anemone::cli::addCheckCommand(app);
    anemone::cli::addFieldCommand(app);
    anemone::cli::addSimulateCommand(app);
    anemone::cli::addBenchCommand(app);
#ifdef ANEMONE_HAVE_RENDER
    anemone::cli::addRenderCommand(app);
    anemone::cli::addViewCommand(app);
    anemone::cli::addExportCommand(app);
#endif
#ifdef ANEMONE_HAVE_VDB
    anemone::cli::addExportFieldCommand(app);
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return anemone::cli::kExitBadInput;
    } catch (const std::bad_alloc&) {
        // The estimate let the scene through, but the process could not get the memory (a
        // limit the budget did not see, or a part the estimate leaves out): the user's to fix.
        std::cerr << fmt::format(
            "anemone: error: ran out of memory (this process may use about {} MiB: the least of "
            "half the machine's memory, its address-space and data limits and its cgroup's "
            "memory.max); make the scene or the run smaller, or pass a lower --max-memory so "
            "that such a scene is refused before it starts\n",
            anemone::defaultMemoryBudget() >> 20);
        return anemone::cli::kExitBadInput;
    } catch (const std::system_error& e) {
        if (e.code() == std::errc::broken_pipe) {
            std::cerr << "anemone: error: the reader of this program's output went away (broken "
                         "pipe); nothing else was written\n";
            return anemone::cli::kExitBadInput;
        }
        std::cerr << "anemone: internal error: " << e.what() << '\n';
        return anemone::cli::kExitFailure;
    } catch (const std::exception& e) {
        std::cerr << "anemone: internal error: " << e.what() << '\n';
        return anemone::cli::kExitFailure;
    }
    return anemone::cli::exitCode();
}
