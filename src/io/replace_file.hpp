// Writing a file in full or not at all, for everything that writes files (PNG, glTF, the CLI's
// outputs, the Python module's writers): write a temporary, then replaceWith() puts it onto the
// target, or removes it when that fails, so a target is never left half-written and an old one is
// never lost.
//
// The temporaries are made so that nobody else can steer them:
// - each is created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW, or mkdir for a folder) under a
//   name with 64 random bits, so a link or a folder planted at a guessed name is never followed,
//   written or removed;
// - what was created is remembered by device and inode, and only that is ever removed (by
//   discardTemporary, or by the signal handler, removeTemporariesFromSignalHandler): a file that
//   someone put in its place is left alone;
// - the registry that the signal handler reads has no fixed size (a run may stage thousands of
//   frames), and a name is shortened so that the temporary of any legal file name is legal too.
//
// Where an output goes (resolveOutput):
// - a symbolic link to a file: the file it points at is replaced, and the link stays;
// - a device, a FIFO, a socket, and anything named under /dev or /proc (/dev/stdout,
//   /proc/self/fd/1): written in place, never replaced; /dev/stdout, /dev/stderr, /dev/fd/N and
//   /proc/self/fd/N write to this process's own descriptor N. Such a target's temporary lives in
//   the system's temporary folder.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace anemone::detail {

/// Where an output's bytes go, once links are resolved.
struct OutputTarget {
    std::filesystem::path path;  ///< the file to replace, or the special file to write in place
    bool inPlace = false;        ///< written into (a device, a FIFO, /dev/..., /proc/...)
    int descriptor = -1;         ///< for /dev/stdout and the like: this process's descriptor
};

/// Where `target` puts its bytes; nullopt with `error` for a link to nothing, or a path that
/// cannot be looked at.
std::optional<OutputTarget> resolveOutput(const std::filesystem::path& target, std::string& error);

/// A file or folder this process created, and the identity it was created with.
struct Temporary {
    std::filesystem::path path;
    dev_t device = 0;
    ino_t inode = 0;
    bool folder = false;
};

/// Creates a new temporary for `target` (resolved by resolveOutput) beside it, or in the
/// system's temporary folder for an in-place target: "NAME.tmp-RANDOM" plus `extension` (for
/// writers that look at the name's ending), registered for removal on a signal. A folder is
/// created with mode 0700.
std::optional<Temporary> createTemporary(const OutputTarget& target, bool folder,
                                         const std::string& extension, std::string& error);

/// Removes a temporary that will not be used: only if it is still what was created (for a
/// folder, the plain files in it, then itself).
void discardTemporary(const Temporary& temporary);

/// Puts `temporary` onto `target` (a rename; for an in-place target, a copy into it); on
/// failure removes `temporary` and says why in `error`. The temporary is checked to be the one
/// created before it is used.
bool replaceWith(const Temporary& temporary, const OutputTarget& target, std::string& error);

/// The common case in one call: `bytes` into a temporary, then onto `target`.
bool writeFileAtomically(const std::filesystem::path& target, const void* bytes, std::size_t size,
                         const std::string& extension, std::string& error);

/// Opens an in-place target for writing: its own descriptor duplicated, a FIFO without blocking
/// (one with no reader is an error, not a hang); -1 with `error` on failure.
int openInPlace(const OutputTarget& target, std::string& error);

/// Copies the file `from` into the open descriptor `out`; a reader that went away is named as
/// such.
bool copyInto(const std::filesystem::path& from, int out, std::string& error);

/// Whether `path` exists and is the same file as `other` (by device and inode, links followed).
bool sameFile(const std::filesystem::path& path, const std::filesystem::path& other);

/// A child (ffmpeg) that writes one of the temporaries: killed before they are removed.
void rememberChild(pid_t pid);
void forgetChild();

/// Makes the registry, so that a signal handler never has to: called before handlers are set.
void prepareTemporaryRegistry();

/// Only async-signal-safe calls (kill, waitpid, lstat, unlink, rmdir): kills the child, removes
/// every registered temporary that is still what was created.
void removeTemporariesFromSignalHandler();

}  // namespace anemone::detail
