// Reading the files a scene names (the scene itself, imported skeletons, a glTF's buffers) the
// one safe way: only regular files (never a FIFO that blocks, a device that never ends, a folder),
// at most a given size, and, unless allowed, only inside a given folder, so that a scene cannot
// make the program read, or say anything about, files elsewhere. The folder is checked on what
// was opened, not on the path before opening it, so a link flipped in between changes nothing.
// Every refusal is a message the caller locates at the key that named the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anemone::detail {

struct InputFileRules {
    std::size_t maxBytes = 0;
    /// The file, with every symbolic link resolved, must lie inside `folder` ("" = the current
    /// folder), unless `anywhere`.
    bool anywhere = false;
    std::filesystem::path folder;
    /// Where to note every file read under these rules (a glTF's buffers, so that no output of
    /// the run may replace one), or null.
    std::vector<std::filesystem::path>* opened = nullptr;
};

/// The file's bytes, or nullopt with `error` set to what is wrong (never a filesystem exception).
std::optional<std::string> readInputFile(const std::filesystem::path& path,
                                         const InputFileRules& rules, std::string& error);

}  // namespace anemone::detail
