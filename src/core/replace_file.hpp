// Writing a file in full or not at all, for the libraries that write files (PNG, glTF): write a
// temporary file beside the target, then replaceWith() renames it onto the target, or removes it
// when that fails, so a target is never left half-written and an old one is never lost.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace anemone::detail {

/// "TARGET.tmp-PID" plus `extension` (for writers that look at the name's ending).
inline std::filesystem::path temporaryBeside(const std::filesystem::path& target,
                                             const std::string& extension = "") {
    std::filesystem::path temporary = target;
    temporary += ".tmp-" + std::to_string(::getpid()) + extension;
    return temporary;
}

/// Renames `temporary` onto `target`; on failure removes `temporary` and says why in `error`.
inline bool replaceWith(const std::filesystem::path& temporary, const std::filesystem::path& target,
                        std::string& error) {
    std::error_code ec;
    std::filesystem::rename(temporary, target, ec);
    if (!ec) return true;
    error = ec.message();
    std::filesystem::remove(temporary, ec);
    return false;
}

}  // namespace anemone::detail
