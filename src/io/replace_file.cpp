// Temporaries nobody else can steer, and outputs put in place whole (replace_file.hpp).
#include "replace_file.hpp"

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
#include <random>

#include <fmt/format.h>

namespace anemone::detail {
namespace {

namespace fs = std::filesystem;

/// The registered temporaries, in storage a signal handler can walk: a list that only grows
/// (slots are reused, never freed), so no slot a handler reads can go away under it.
class TemporaryRegistry {
public:
    static TemporaryRegistry& instance() {
        static TemporaryRegistry registry;
        return registry;
    }
    void remember(const Temporary& t) {
        const std::string s = t.path.string();
        if (s.size() >= PATH_MAX) return;  // cannot happen: the kernel refuses such paths
        Slot* slot = claim();
        std::memcpy(slot->path.data(), s.c_str(), s.size() + 1);
        slot->device = t.device;
        slot->inode = t.inode;
        slot->folder = t.folder;
        slot->ready.store(true);
    }
    void forget(const Temporary& t) {
        const std::string s = t.path.string();
        for (Slot* slot = head_.load(); slot; slot = slot->next) {
            if (slot->ready.load() && slot->inode == t.inode && slot->device == t.device &&
                s == slot->path.data()) {
                slot->ready.store(false);
                slot->claimed.store(false);
                return;
            }
        }
    }
    /// Whether `path` is a registered temporary, still what was created.
    bool holds(const fs::path& path) const {
        const std::string s = path.string();
        struct stat info {};
        if (::lstat(path.c_str(), &info) != 0) return false;
        for (Slot* slot = head_.load(); slot; slot = slot->next) {
            if (slot->ready.load() && !slot->folder && slot->inode == info.st_ino &&
                slot->device == info.st_dev && s == slot->path.data())
                return true;
        }
        return false;
    }
    void rememberChild(pid_t pid) { child_.store(pid); }
    void forgetChild() { child_.store(0); }

    void removeAllFromSignalHandler() {
        if (const pid_t child = child_.load(); child > 0) {
            ::kill(child, SIGKILL);
            ::waitpid(child, nullptr, 0);
        }
        for (Slot* slot = head_.load(); slot; slot = slot->next) {
            if (!slot->ready.load()) continue;
            struct stat info {};
            if (::lstat(slot->path.data(), &info) != 0 || info.st_dev != slot->device ||
                info.st_ino != slot->inode)
                continue;  // not what this process made: never touched
            if (slot->folder)
                removeFlatFolder(slot->path.data());
            else
                ::unlink(slot->path.data());
        }
    }

private:
    struct Slot {
        std::atomic<bool> claimed{false}, ready{false};
        dev_t device = 0;
        ino_t inode = 0;
        bool folder = false;
        std::array<char, PATH_MAX> path{};
        Slot* next = nullptr;  // set before the slot is published, never changed after
    };

    Slot* claim() {
        for (Slot* slot = head_.load(); slot; slot = slot->next) {
            bool expected = false;
            if (slot->claimed.compare_exchange_strong(expected, true)) return slot;
        }
        auto* slot = new Slot;  // lives as long as the process: a handler may be reading it
        slot->claimed.store(true);
        slot->next = head_.load();
        while (!head_.compare_exchange_weak(slot->next, slot)) {
        }
        return slot;
    }

    /// A staged folder of frames: its files, then itself, with raw system calls only.
    static void removeFlatFolder(const char* path) {
#if defined(__EMSCRIPTEN__)
        (void)path;  // WebAssembly has no signals, so no handler ever runs this
#else
        const int dir = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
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

    std::atomic<Slot*> head_{nullptr};
    std::atomic<pid_t> child_{0};
};

bool startsWith(const fs::path& path, const char* folder) {
    return path.string().rfind(folder, 0) == 0;
}

/// /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N and /proc/PID/fd/N of this process:
/// the descriptor N; -1 for anything else.
int ownDescriptor(const fs::path& path) {
    const std::string s = path.string();
    if (s == "/dev/stdout") return 1;
    if (s == "/dev/stderr") return 2;
    for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"),
                                      "/proc/" + std::to_string(::getpid()) + "/fd/"}) {
        if (s.rfind(prefix, 0) != 0 || s.size() == prefix.size() || s.size() > prefix.size() + 9)
            continue;
        const std::string digits = s.substr(prefix.size());
        if (digits.find_first_not_of("0123456789") != std::string::npos) return -1;
        return std::stoi(digits);
    }
    return -1;
}

/// A target named under /dev or /proc: written in place, and it must exist.
std::optional<OutputTarget> specialTarget(const fs::path& path, std::string& error) {
    OutputTarget target{path, true, ownDescriptor(path)};
    if (target.descriptor >= 0) {
        if (::fcntl(target.descriptor, F_GETFD) < 0) {
            error = "this process has no such open descriptor; write to a file instead";
            return std::nullopt;
        }
        return target;
    }
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) {
        error = errno == ENOENT ? "nothing of that name exists; an output under /dev or /proc "
                                  "is written in place and must exist already"
                                : std::strerror(errno);
        return std::nullopt;
    }
    return target;
}

std::string randomSuffix() {
    std::random_device device;
    const std::uint64_t bits = (std::uint64_t(device()) << 32) ^ device();
    char text[17];
    for (int k = 0; k < 16; ++k) text[k] = "0123456789abcdef"[(bits >> (4 * k)) & 15];
    text[16] = '\0';
    return text;
}

/// Holds back every signal for its lifetime (they are delivered when it ends).
class SignalsHeld {
public:
    SignalsHeld() {
#if !defined(__EMSCRIPTEN__)
        sigset_t all;
        sigfillset(&all);
        ::pthread_sigmask(SIG_BLOCK, &all, &before_);
#endif
    }
    ~SignalsHeld() {
#if !defined(__EMSCRIPTEN__)
        ::pthread_sigmask(SIG_SETMASK, &before_, nullptr);
#endif
    }
    SignalsHeld(const SignalsHeld&) = delete;
    SignalsHeld& operator=(const SignalsHeld&) = delete;

#if !defined(__EMSCRIPTEN__)
private:
    sigset_t before_{};
#endif
};

/// Writes all `size` bytes to `fd`, going on after interruptions and short writes.
bool writeAll(int fd, const char* bytes, std::size_t size) {
    for (std::size_t done = 0; done < size;) {
        const ssize_t w = ::write(fd, bytes + done, size - done);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return false;
        done += std::size_t(w);
    }
    return true;
}

/// Why a temporary could not be made in `folder`, with the fix where it is the user's.
std::string creationError(const fs::path& folder, int error) {
    if (error == EACCES || error == EPERM || error == EROFS) {
        return fmt::format("cannot write in the folder {} ({}); choose a folder you can write to",
                           folder.empty() ? std::string(".") : folder.string(),
                           std::strerror(error));
    }
    if (error == ENOENT) {
        return fmt::format("the folder {} does not exist; create it first", folder.string());
    }
    return fmt::format("cannot create a file in {}: {}", folder.string(), std::strerror(error));
}

/// The identity of what `path` names now, without following a link; false if nothing.
bool identityOf(const fs::path& path, dev_t& device, ino_t& inode) {
    struct stat info {};
    if (::lstat(path.c_str(), &info) != 0) return false;
    device = info.st_dev;
    inode = info.st_ino;
    return true;
}

bool stillOurs(const Temporary& t) {
    dev_t device = 0;
    ino_t inode = 0;
    return identityOf(t.path, device, inode) && device == t.device && inode == t.inode;
}

}  // namespace

std::optional<OutputTarget> resolveOutput(const fs::path& given, std::string& error) {
    std::error_code ec;
    fs::path path = given;
    for (int hop = 0; hop <= 40; ++hop) {
        const fs::path normal = fs::absolute(path, ec).lexically_normal();
        if (!ec && (startsWith(normal, "/dev/") || startsWith(normal, "/proc/")))
            return specialTarget(normal, error);
        struct stat info {};
        if (::lstat(path.c_str(), &info) != 0) {
            if (errno != ENOENT) {
                error = fmt::format("cannot use this path: {}", std::strerror(errno));
                return std::nullopt;
            }
            if (hop > 0) {
                error = fmt::format(
                    "a symbolic link to {}, which does not exist; point it at a file or give "
                    "another name",
                    path.string());
                return std::nullopt;
            }
            return OutputTarget{path, false, -1};
        }
        if (!S_ISLNK(info.st_mode)) {
            const bool plain = S_ISREG(info.st_mode) || S_ISDIR(info.st_mode);
            return OutputTarget{path, !plain, -1};
        }
        const fs::path link = fs::read_symlink(path, ec);
        // A relative link is relative to the real folder the link lies in.
        const fs::path folder =
            ec ? fs::path() : fs::canonical(fs::absolute(path, ec).parent_path(), ec);
        if (ec) {
            error = fmt::format("cannot follow the link: {}", ec.message());
            return std::nullopt;
        }
        path = link.is_absolute() ? link : (folder / link).lexically_normal();
    }
    error = "too many levels of symbolic links";
    return std::nullopt;
}

std::optional<Temporary> createTemporary(const OutputTarget& target, bool folder,
                                         const std::string& extension, std::string& error) {
    std::error_code ec;
    fs::path where = target.path.parent_path();
    std::string name = target.path.filename().string();
    if (target.inPlace) {
        where = fs::temp_directory_path(ec);
        if (ec) where = "/tmp";
        if (name.empty() || name == "." || name == "..") name = "output";
    }
    // Made and registered with signals held back: one arriving in between would find a file
    // that is not registered yet, and leave it behind.
    const SignalsHeld held;
    for (int attempt = 0; attempt < 16; ++attempt) {
        // NAME_MAX bytes at most, so that a temporary of any legal name is legal too.
        const std::string suffix = ".tmp-" + randomSuffix() + extension;
        const std::size_t keep = std::min(name.size(), std::size_t(NAME_MAX) - suffix.size());
        Temporary t;
        t.path = where / (name.substr(0, keep) + suffix);
        t.folder = folder;
        if (folder) {
            if (::mkdir(t.path.c_str(), 0700) != 0) {
                if (errno == EEXIST) continue;
                error = creationError(where, errno);
                return std::nullopt;
            }
        } else {
            const int fd =
                ::open(t.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
            if (fd < 0) {
                if (errno == EEXIST) continue;
                error = creationError(where, errno);
                return std::nullopt;
            }
            ::close(fd);
        }
        if (!identityOf(t.path, t.device, t.inode)) {
            error = fmt::format("the temporary {} vanished as it was made", t.path.string());
            return std::nullopt;
        }
        TemporaryRegistry::instance().remember(t);
        return t;
    }
    error = fmt::format("cannot make a temporary name in {} (16 tries)", where.string());
    return std::nullopt;
}

void discardTemporary(const Temporary& t) {
    if (stillOurs(t)) {
        if (t.folder) {
            std::error_code ec;
            for (const fs::directory_entry& entry : fs::directory_iterator(t.path, ec)) {
                std::error_code ignored;
                if (!entry.is_directory(ignored)) fs::remove(entry.path(), ignored);
            }
            ::rmdir(t.path.c_str());
        } else {
            ::unlink(t.path.c_str());
        }
    }
    TemporaryRegistry::instance().forget(t);
}

int openInPlace(const OutputTarget& target, std::string& error) {
    if (target.descriptor >= 0) {
        const int fd = ::fcntl(target.descriptor, F_DUPFD_CLOEXEC, 0);
        if (fd < 0) error = std::strerror(errno);
        return fd;
    }
    struct stat info {};
    const bool regular = ::stat(target.path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
    const int fd = ::open(target.path.c_str(),
                          O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | (regular ? O_TRUNC : 0));
    if (fd < 0) {
        error = errno == ENXIO ? "a FIFO that nobody reads; start its reader first"
                               : std::strerror(errno);
        return -1;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

bool copyInto(const fs::path& from, int out, std::string& error) {
    const int in = ::open(from.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    bool ok = in >= 0;
    if (!ok) error = std::strerror(errno);
    std::array<char, 1 << 16> buffer;
    while (ok) {
        const ssize_t n = ::read(in, buffer.data(), buffer.size());
        if (n == 0) break;
        if (n < 0 && errno == EINTR) continue;
        ok = n > 0 && writeAll(out, buffer.data(), std::size_t(n));
        if (!ok) {
            error = errno == EPIPE ? "the reader went away before the end (broken pipe)"
                                   : std::strerror(errno);
        }
    }
    if (in >= 0) ::close(in);
    return ok;
}

bool replaceWith(const Temporary& temporary, const OutputTarget& target, std::string& error) {
    if (!stillOurs(temporary)) {
        error = fmt::format("the temporary {} was replaced by something else; nothing was written",
                            temporary.path.string());
        TemporaryRegistry::instance().forget(temporary);
        return false;
    }
    if (target.inPlace) {
        const int out = openInPlace(target, error);
        const bool ok = out >= 0 && copyInto(temporary.path, out, error);
        if (out >= 0) ::close(out);
        discardTemporary(temporary);
        return ok;
    }
    if (::rename(temporary.path.c_str(), target.path.c_str()) != 0) {
        const int why = errno;
        error = why == EISDIR || why == ENOTEMPTY || why == EEXIST
                    ? "a folder of that name is in the way; remove it or give another name"
                : why == EACCES || why == EPERM || why == EROFS
                    ? creationError(target.path.parent_path(), why)
                    : std::strerror(why);
        discardTemporary(temporary);
        return false;
    }
    TemporaryRegistry::instance().forget(temporary);
    return true;
}

namespace {

/// Writes all of `bytes` into the file `path` (not followed if a link), from its start.
bool writeWhole(const fs::path& path, const void* bytes, std::size_t size, std::string& error) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_NOFOLLOW | O_CLOEXEC);
    bool ok = fd >= 0 && writeAll(fd, static_cast<const char*>(bytes), size);
    if (!ok) error = fmt::format("writing failed: {}", std::strerror(errno));
    if (fd >= 0 && ::close(fd) != 0 && ok) {
        ok = false;
        error = fmt::format("writing failed: {}", std::strerror(errno));
    }
    return ok;
}

}  // namespace

bool writeFileAtomically(const fs::path& path, const void* bytes, std::size_t size,
                         const std::string& extension, std::string& error) {
    // A temporary the caller staged (the command line's outputs) is written as it is.
    if (TemporaryRegistry::instance().holds(path)) return writeWhole(path, bytes, size, error);
    const std::optional<OutputTarget> target = resolveOutput(path, error);
    if (!target) return false;
    const std::optional<Temporary> temporary = createTemporary(*target, false, extension, error);
    if (!temporary) return false;
    if (!writeWhole(temporary->path, bytes, size, error)) {
        discardTemporary(*temporary);
        return false;
    }
    return replaceWith(*temporary, *target, error);
}

bool sameFile(const fs::path& path, const fs::path& other) {
    struct stat a {
    }, b{};
    return ::stat(path.c_str(), &a) == 0 && ::stat(other.c_str(), &b) == 0 &&
           a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

void rememberChild(pid_t pid) {
    TemporaryRegistry::instance().rememberChild(pid);
}
void forgetChild() {
    TemporaryRegistry::instance().forgetChild();
}

void prepareTemporaryRegistry() {
    (void)TemporaryRegistry::instance();
}

void removeTemporariesFromSignalHandler() {
    TemporaryRegistry::instance().removeAllFromSignalHandler();
}

}  // namespace anemone::detail
