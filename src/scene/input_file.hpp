// Reading the files a scene names (the scene itself, imported skeletons, a glTF's buffers) the
// one safe way: only regular files (never a FIFO that blocks, a device that never ends, a folder),
// at most a given size, and, unless allowed, only inside a given folder, so that a scene cannot
// make the program read, or say anything about, files elsewhere. Every refusal is a message
// the caller locates at the key that named the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace anemone::detail {

struct InputFileRules {
    std::size_t maxBytes = 0;
    /// The file, with every symbolic link resolved, must lie inside `folder` ("" = the current
    /// folder), unless `anywhere`.
    bool anywhere = false;
    std::filesystem::path folder;
};

/// The file's bytes, or nullopt with `error` set to what is wrong (never a filesystem exception).
std::optional<std::string> readInputFile(const std::filesystem::path& path,
                                         const InputFileRules& rules, std::string& error);

}  // namespace anemone::detail
