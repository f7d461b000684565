// Writing a file in full or not at all, for everything that writes files (PNG, glTF, the CLI's
// outputs): write a temporary file beside the target, then replaceWith() puts it onto the target,
// or removes it when that fails, so a target is never left half-written and an old one is never
// lost. Every temporary is registered, so that a process killed by SIGINT or SIGTERM can remove
// them from its signal handler (removeTemporariesFromSignalHandler, async-signal-safe).
//
// A target that exists and is not a regular file (a character device such as /dev/null, a FIFO
// with a reader) is never replaced by a regular file: its temporary lives in the system's
// temporary folder and replaceWith() copies the bytes into the target in place.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

namespace anemone::detail {

/// The process's temporary files and child processes, in fixed storage a signal handler can read.
class TemporaryRegistry {
public:
    static TemporaryRegistry& instance() {
        static TemporaryRegistry registry;
        return registry;
    }
    /// Remembers `path` until forget(); a path too long for a slot (or a full table) is simply
    /// not remembered: a signal would leave that one file behind, nothing worse.
    void remember(const std::filesystem::path& path) {
        const std::string s = path.string();
        if (s.size() >= kPathBytes) return;
        for (Slot& slot : files_) {
            bool expected = false;
            if (!slot.claimed.compare_exchange_strong(expected, true)) continue;
            std::memcpy(slot.path.data(), s.c_str(), s.size() + 1);
            slot.ready.store(true);
            return;
        }
    }
    void forget(const std::filesystem::path& path) {
        const std::string s = path.string();
        for (Slot& slot : files_) {
            if (slot.ready.load() && s == slot.path.data()) {
                slot.ready.store(false);
                slot.claimed.store(false);
                return;
            }
        }
    }
    /// A child (ffmpeg) that writes one of the temporaries: killed before they are removed.
    void rememberChild(pid_t pid) { child_.store(pid); }
    void forgetChild() { child_.store(0); }

    /// Only async-signal-safe calls: kill, waitpid, unlink.
    void removeAllFromSignalHandler() {
        if (const pid_t child = child_.load(); child > 0) {
            ::kill(child, SIGKILL);
            ::waitpid(child, nullptr, 0);
        }
        for (Slot& slot : files_) {
            if (!slot.ready.load()) continue;
            if (::unlink(slot.path.data()) != 0 && errno == EISDIR)
                removeFlatFolder(slot.path.data());
        }
    }

private:
    /// A staged folder of frames: its files, then itself, with raw system calls only.
    static void removeFlatFolder(const char* path) {
#if defined(__EMSCRIPTEN__)
        // WebAssembly has no signals, so nothing here runs in a signal handler; and no raw
        // getdents64 system call either.
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
#else
        const int dir = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (dir < 0) return;
        alignas(8) char buffer[4096];
        for (;;) {
            const long n = ::syscall(SYS_getdents64, dir, buffer, sizeof buffer);
            if (n <= 0) break;
            for (long offset = 0; offset < n;) {
                struct Entry {
                    std::uint64_t inode;
                    std::int64_t next;
                    unsigned short length;
                    unsigned char type;
                    char name[1];
                };
                const auto* entry = reinterpret_cast<const Entry*>(buffer + offset);
                if (std::strcmp(entry->name, ".") != 0 && std::strcmp(entry->name, "..") != 0)
                    ::unlinkat(dir, entry->name, 0);
                offset += entry->length;
            }
        }
        ::close(dir);
        ::rmdir(path);
#endif
    }

    static constexpr std::size_t kPathBytes = PATH_MAX;
    struct Slot {
        std::atomic<bool> claimed{false}, ready{false};
        std::array<char, kPathBytes> path{};
    };
    std::array<Slot, 32> files_;
    std::atomic<pid_t> child_{0};
};

/// Whether `target` exists and is something other than a regular file or a folder (a device, a
/// FIFO, a socket), which is written in place and never replaced.
inline bool isSpecialFile(const std::filesystem::path& target) {
    std::error_code ec;
    const auto status = std::filesystem::status(target, ec);
    return !ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
           !std::filesystem::is_directory(status);
}

/// "TARGET.tmp-PID" plus `extension` (for writers that look at the name's ending), registered for
/// removal on a signal. For a special target, the same name in the system's temporary folder.
inline std::filesystem::path temporaryBeside(const std::filesystem::path& target,
                                             const std::string& extension = "") {
    std::filesystem::path temporary = target;
    if (isSpecialFile(target)) {
        std::error_code ec;
        temporary = std::filesystem::temp_directory_path(ec) / target.filename();
    }
    temporary += ".tmp-" + std::to_string(::getpid()) + extension;
    TemporaryRegistry::instance().remember(temporary);
    return temporary;
}

/// Removes a temporary that will not be used.
inline void discardTemporary(const std::filesystem::path& temporary) {
    std::error_code ec;
    std::filesystem::remove_all(temporary, ec);
    TemporaryRegistry::instance().forget(temporary);
}

/// Opens an existing special file for writing, in place. A FIFO is opened without blocking, so
/// one with no reader is an error instead of a hang; -1 with `error` on failure.
inline int openSpecialForWriting(const std::filesystem::path& target, std::string& error) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        error = errno == ENXIO ? "a FIFO that nobody reads; start its reader first"
                               : std::strerror(errno);
        return -1;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

/// Copies the file `from` into the open descriptor `out`.
inline bool copyInto(const std::filesystem::path& from, int out, std::string& error) {
    const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
    bool ok = in >= 0;
    if (!ok) error = std::strerror(errno);
    std::array<char, 1 << 16> buffer;
    while (ok) {
        const ssize_t n = ::read(in, buffer.data(), buffer.size());
        if (n == 0) break;
        if (n < 0 && errno == EINTR) continue;
        ok = n > 0;
        for (ssize_t done = 0; ok && done < n;) {
            const ssize_t w = ::write(out, buffer.data() + done, std::size_t(n - done));
            if (w < 0 && errno == EINTR) continue;
            ok = w > 0;
            done += w > 0 ? w : 0;
        }
        if (!ok) error = std::strerror(errno);
    }
    if (in >= 0) ::close(in);
    return ok;
}

/// Copies `from` into the existing special file `target`, in place.
inline bool copyInPlace(const std::filesystem::path& from, const std::filesystem::path& target,
                        std::string& error) {
    const int out = openSpecialForWriting(target, error);
    if (out < 0) return false;
    const bool ok = copyInto(from, out, error);
    ::close(out);
    return ok;
}

/// Puts `temporary` onto `target` (a rename; for a special target, a copy into it); on failure
/// removes `temporary` and says why in `error`.
inline bool replaceWith(const std::filesystem::path& temporary, const std::filesystem::path& target,
                        std::string& error) {
    std::error_code ec;
    bool ok = true;
    if (isSpecialFile(target)) {
        ok = copyInPlace(temporary, target, error);
        discardTemporary(temporary);
        return ok;
    }
    std::filesystem::rename(temporary, target, ec);
    if (ec) {
        error = ec.message();
        discardTemporary(temporary);
        return false;
    }
    TemporaryRegistry::instance().forget(temporary);
    return true;
}

}  // namespace anemone::detail
