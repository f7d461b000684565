// The `anemone` command: check, field, simulate, bench, and render, view, export.
#include <exception>
#include <iostream>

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
    } catch (const std::exception& e) {
        std::cerr << "anemone: internal error: " << e.what() << '\n';
        return anemone::cli::kExitFailure;
    }
    return anemone::cli::exitCode();
}
