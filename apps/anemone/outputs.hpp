// The output files of one run, written in full or not at all, and all together: every output is
// checked before the run starts (its folder exists, it is not one of the inputs, it is not a
// folder or a FIFO nobody reads), written to a temporary beside its target during the run, and
// only commit() — once every output is ready — puts them onto their targets. A failed or
// interrupted run leaves every file on disk as it was (SIGINT and SIGTERM remove the temporaries:
// installTemporaryCleanup()).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anemone::cli {

/// Removes the registered temporaries (and kills an encoder child) on SIGINT, SIGTERM, SIGHUP,
/// then dies of the signal as it would have. Called once by main().
void installTemporaryCleanup();

class RunOutputs {
public:
    /// `inputs`: files the run reads (the scene, its imports); no output may be one of them.
    explicit RunOutputs(std::vector<std::filesystem::path> inputs);
    ~RunOutputs();
    RunOutputs(const RunOutputs&) = delete;
    RunOutputs& operator=(const RunOutputs&) = delete;

    /// Checks `target` and returns the temporary file to write it to, or nullopt with `error`.
    std::optional<std::filesystem::path> file(const std::string& target, std::string& error);
    /// The same for a folder of files (frames): a temporary folder whose files are moved into
    /// `target` (created if needed) on commit.
    std::optional<std::filesystem::path> folder(const std::string& target, std::string& error);

    /// Puts every output onto its target, in the order they were asked for; false with the
    /// target and the reason in `error`.
    bool commit(std::string& error);

private:
    struct Staged {
        std::filesystem::path target, temporary;
        bool folder = false;
        /// A FIFO, opened when staged and held for the run: opening it only to check for a
        /// reader, then again at the end, would hand that reader an end of file in between.
        int fifo = -1;
    };
    std::optional<std::string> refusal(const std::filesystem::path& target, bool folder) const;
    std::vector<std::filesystem::path> inputs_;
    std::vector<Staged> staged_;
    bool committed_ = false;
};

}  // namespace anemone::cli
