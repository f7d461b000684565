#include "input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

namespace anemone::detail {
namespace {

namespace fs = std::filesystem;

/// The real path of what `fd` has open: checked after opening, so that a link flipped between a
/// check and the open cannot slip another file in. WebAssembly has no /proc: there the path
/// itself is resolved (its file system is the page's own, with nobody else to race).
std::optional<fs::path> openedPath(int fd, const fs::path& path, std::string& error) {
    std::error_code ec;
#if defined(__EMSCRIPTEN__)
    (void)fd;
    fs::path file = fs::weakly_canonical(path, ec);
#else
    (void)path;
    fs::path file = fs::read_symlink("/proc/self/fd/" + std::to_string(fd), ec);
#endif
    if (ec) {
        error = fmt::format("cannot resolve the path: {}", ec.message());
        return std::nullopt;
    }
    return file;
}

/// Whether `file` (resolved) lies inside `folder` (resolved here).
bool liesInside(const fs::path& file, const fs::path& folder, std::string& error) {
    std::error_code ec;
    const fs::path root = fs::weakly_canonical(folder.empty() ? fs::path(".") : folder, ec);
    if (ec) {
        error = fmt::format("cannot resolve the folder {}: {}", folder.string(), ec.message());
        return false;
    }
    const auto [rootEnd, fileAt] =
        std::mismatch(root.begin(), root.end(), file.begin(), file.end());
    if (rootEnd == root.end()) return true;
    error = fmt::format(
        "refused: it lies outside {} (a scene may read only files in its own folder; pass "
        "--allow-outside-files to allow others)",
        root.string());
    return false;
}

}  // namespace

std::optional<std::string> readInputFile(const fs::path& path, const InputFileRules& rules,
                                         std::string& error) {
    // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat below refuses it anyway.
    // Opened first, then what was opened is checked (the folder, the kind of file).
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        const int why = errno;
        // A path outside the folder gets the same refusal whether or not it exists, so that
        // the message tells nothing about files elsewhere.
        std::error_code ec;
        const fs::path resolved = fs::weakly_canonical(fs::absolute(path, ec), ec);
        if ((why == ENOENT || why == ENOTDIR) && !ec && !rules.anywhere &&
            !liesInside(resolved, rules.folder, error))
            return std::nullopt;
        error = why == ENOENT
                    ? fmt::format("does not exist (looked for {}); check the path", path.string())
                    : std::strerror(why);
        return std::nullopt;
    }
    if (!rules.anywhere) {
        const std::optional<fs::path> file = openedPath(fd, path, error);
        if (!file || !liesInside(*file, rules.folder, error)) {
            ::close(fd);
            return std::nullopt;
        }
    }
    struct stat info {};
    std::optional<std::string> bytes;
    if (::fstat(fd, &info) != 0) {
        error = std::strerror(errno);
    } else if (S_ISDIR(info.st_mode)) {
        error = "this is a folder, not a file";
    } else if (!S_ISREG(info.st_mode)) {
        error = "not a regular file (a device, a FIFO or a socket); give a file";
    } else if (static_cast<std::uint64_t>(info.st_size) > rules.maxBytes) {
        error =
            fmt::format("the file is {} bytes; at most {} are read", info.st_size, rules.maxBytes);
    } else {
        std::string text(static_cast<std::size_t>(info.st_size), '\0');
        std::size_t done = 0;
        while (done < text.size()) {
            const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            done += static_cast<std::size_t>(n);
        }
        text.resize(done);  // a file that shrank while read is read as it is now
        bytes = std::move(text);
        if (rules.opened) rules.opened->push_back(path);
    }
    ::close(fd);
    return bytes;
}

}  // namespace anemone::detail
