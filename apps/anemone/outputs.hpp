// The output files of one run, written in full or not at all, and all together: every output is
// checked before the run starts (its folder exists and can be written, it is not one of the
// inputs, not the same file as another output under another spelling, not a file inside a
// folder output, not a FIFO nobody reads), written to a temporary made exclusively under a
// random name during the run (src/io/replace_file.hpp), and only commit() — once every output is
// ready and every target checked — puts them onto their targets. A failed or interrupted run
// leaves every file on disk as it was (every signal that would end the process removes the
// temporaries first: installTemporaryCleanup()).
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/replace_file.hpp"

namespace anemone::cli {

/// Removes the registered temporaries (and kills an encoder child) on every signal whose default
/// action ends the process and that can be caught and is not a fault (SIGHUP, SIGINT, SIGQUIT,
/// SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU, SIGXFSZ, SIGIO, SIGPWR), then
/// dies of the signal as it would have. A signal ignored when the program started (nohup) stays
/// ignored. SIGPIPE is ignored: a reader that went away is an error message for the write that
/// met it. Called once by main().
void installTemporaryCleanup();

/// Where the run's messages go: stdout, or stderr once an output is this process's stdout (so
/// that `simulate --out /dev/stdout | reader` gets only the data).
std::FILE* messages();

class RunOutputs {
public:
    /// `inputs`: files the run reads (the scene, its imports, their buffers); no output may be
    /// one of them.
    explicit RunOutputs(std::vector<std::filesystem::path> inputs);
    ~RunOutputs();
    RunOutputs(const RunOutputs&) = delete;
    RunOutputs& operator=(const RunOutputs&) = delete;

    /// Checks `target` and returns the temporary file to write it to, or nullopt with `error`.
    std::optional<std::filesystem::path> file(const std::string& target, std::string& error);
    /// The same for a folder of files (frames): a temporary folder whose files are moved into
    /// `target` (created if needed) on commit.
    std::optional<std::filesystem::path> folder(const std::string& target, std::string& error);

    /// Checks that every output can still be put in place (no folder, FIFO or other non-file in
    /// the way of a file, the frames included), then puts each onto its target, in the order they
    /// were asked for; false with the target and the reason in `error`, before anything is
    /// touched when a check fails.
    bool commit(std::string& error);

private:
    struct Staged {
        std::string given;               ///< as the user wrote it, for messages
        detail::OutputTarget target;     ///< links resolved
        std::filesystem::path identity;  ///< absolute and normal, to compare spellings
        detail::Temporary temporary;
        bool folder = false;
        /// A FIFO, opened when staged and held for the run: opening it only to check for a
        /// reader, then again at the end, would hand that reader an end of file in between.
        int fifo = -1;
    };
    std::optional<std::string> refusal(const Staged& candidate) const;
    std::optional<std::string> blockedTarget(const Staged& s) const;
    std::optional<Staged> stage(const std::string& target, bool folder, std::string& error);
    /// stage(), then the staged output indexed (below); its temporary.
    std::optional<std::filesystem::path> stageAndRemember(const std::string& target, bool folder,
                                                          std::string& error);
    std::vector<std::filesystem::path> inputs_;
    std::vector<Staged> staged_;
    /// Indices into staged_: by identity, by (device, inode) of a target that exists, folders.
    std::map<std::filesystem::path, std::size_t> byIdentity_;
    std::map<std::pair<dev_t, ino_t>, std::size_t> byInode_;
    std::vector<std::size_t> folders_;
    bool committed_ = false;
};

}  // namespace anemone::cli
