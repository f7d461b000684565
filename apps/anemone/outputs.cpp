#include "outputs.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstring>

namespace anemone::cli {
namespace fs = std::filesystem;

namespace {

bool messagesToStderr = false;

extern "C" void removeTemporariesAndDie(int signal) {
    detail::removeTemporariesFromSignalHandler();
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

/// The signals whose default action ends the process and that are not faults of the program
/// itself (those are the sanitizers' and the debugger's to report).
constexpr int kEndingSignals[] = {
    SIGHUP,    SIGINT,    SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2,
    SIGALRM,   SIGVTALRM, SIGPROF, SIGXCPU, SIGXFSZ,
#ifdef SIGIO
    SIGIO,
#endif
#ifdef SIGPWR
    SIGPWR,
#endif
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
};

/// An absolute, normal spelling of `path` with the links of its existing part resolved: two
/// spellings of one file (a.png, ./a.png, dir/../a.png) give the same identity.
fs::path identityOf(const fs::path& path) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec).lexically_normal();
    const fs::path resolved = fs::weakly_canonical(absolute, ec);
    return ec ? absolute : resolved;
}

bool isInside(const fs::path& path, const fs::path& folder) {
    const auto [folderEnd, pathAt] =
        std::mismatch(folder.begin(), folder.end(), path.begin(), path.end());
    return folderEnd == folder.end() && pathAt != path.end();
}

bool isStdout(const detail::OutputTarget& target) {
    if (target.descriptor >= 0) return target.descriptor == STDOUT_FILENO;
    struct stat out {
    }, file{};
    return target.inPlace && ::fstat(STDOUT_FILENO, &out) == 0 &&
           ::stat(target.path.c_str(), &file) == 0 && out.st_dev == file.st_dev &&
           out.st_ino == file.st_ino;
}

/// What is at `path` if it is in the way of a file put there by rename; nullopt if nothing is.
std::optional<std::string> inTheWayOfAFile(const fs::path& path) {
    struct stat info {};
    if (::lstat(path.c_str(), &info) != 0 || S_ISREG(info.st_mode) || S_ISLNK(info.st_mode))
        return std::nullopt;
    return fmt::format("{} is {} in the way of a file; remove it or give another name",
                       path.string(), S_ISDIR(info.st_mode) ? "a folder" : "a special file");
}

}  // namespace

void installTemporaryCleanup() {
    detail::prepareTemporaryRegistry();  // made here, never in the handler
    struct sigaction action {};
    action.sa_handler = removeTemporariesAndDie;
    sigemptyset(&action.sa_mask);
    for (const int signal : kEndingSignals) sigaddset(&action.sa_mask, signal);
    for (const int signal : kEndingSignals) {
        struct sigaction before {};
        if (::sigaction(signal, nullptr, &before) == 0 && before.sa_handler == SIG_IGN) continue;
        ::sigaction(signal, &action, nullptr);
    }
    std::signal(SIGPIPE, SIG_IGN);
}

std::FILE* messages() {
    return messagesToStderr ? stderr : stdout;
}

RunOutputs::RunOutputs(std::vector<fs::path> inputs) : inputs_(std::move(inputs)) {}

RunOutputs::~RunOutputs() {
    for (const Staged& s : staged_) {
        if (s.fifo >= 0) ::close(s.fifo);
        if (!committed_) detail::discardTemporary(s.temporary);
    }
}

std::optional<std::string> RunOutputs::refusal(const Staged& c) const {
    const fs::path& path = c.target.path;
    std::error_code ec;
    if (!c.target.inPlace) {
        const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
        if (!fs::is_directory(parent, ec)) {
            return ec && ec != std::errc::no_such_file_or_directory
                       ? fmt::format("cannot use the folder {}: {}", parent.string(), ec.message())
                       : fmt::format("the folder {} does not exist; create it first",
                                     parent.string());
        }
        if (::access(parent.c_str(), W_OK | X_OK) != 0) {
            return fmt::format(
                "cannot write in the folder {} ({}); choose a folder you can write to",
                parent.string(), std::strerror(errno));
        }
    }
    const fs::file_status status = fs::status(path, ec);
    if (fs::exists(status)) {
        if (!c.folder && fs::is_directory(status))
            return "this is a folder; give a file name (or a folder output where allowed)";
        if (c.folder && !fs::is_directory(status))
            return "a file of that name exists; frames need a folder";
    }
    for (const fs::path& input : inputs_) {
        if (detail::sameFile(path, input) || c.identity == identityOf(input)) {
            return fmt::format(
                "this is one of the run's inputs ({}); writing it would destroy it: choose "
                "another output name",
                input.string());
        }
    }
    // By spelling, by inode and by descriptor, in maps: a run may stage 100,000 frames.
    struct stat info {};
    const bool exists = ::stat(path.c_str(), &info) == 0;
    const Staged* same = nullptr;
    if (const auto it = byIdentity_.find(c.identity); it != byIdentity_.end())
        same = &staged_[it->second];
    if (const auto it = byInode_.find({info.st_dev, info.st_ino});
        !same && exists && it != byInode_.end())
        same = &staged_[it->second];
    if (c.target.descriptor >= 0) {
        for (const Staged& s : staged_)
            if (!same && c.target.descriptor == s.target.descriptor) same = &s;
    }
    if (same) return fmt::format("the same file as the output {}", same->given);
    // A file inside a folder output, or (for a folder) an output already staged inside it.
    const auto inside = [](const Staged& file, const Staged& folder) {
        return fmt::format(
            "{} lies inside the folder {}, whose files this run writes; put it elsewhere",
            file.given, folder.given);
    };
    for (const std::size_t k : folders_)
        if (isInside(c.identity, staged_[k].identity)) return inside(c, staged_[k]);
    if (c.folder) {
        for (const Staged& s : staged_)
            if (isInside(s.identity, c.identity)) return inside(s, c);
    }
    return std::nullopt;
}

std::optional<RunOutputs::Staged> RunOutputs::stage(const std::string& given, bool folder,
                                                    std::string& error) {
    if (given.empty() || fs::path(given).filename().empty()) {
        error = "an output needs a file name";
        return std::nullopt;
    }
    std::optional<detail::OutputTarget> target = detail::resolveOutput(given, error);
    if (!target) return std::nullopt;
    if (folder && target->inPlace) {
        error = "frames need a folder, not a device or a FIFO";
        return std::nullopt;
    }
    Staged s{given, *target, identityOf(target->path), {}, folder};
    if (const auto why = refusal(s)) {
        error = *why;
        return std::nullopt;
    }
    const auto temporary = detail::createTemporary(s.target, folder, "", error);
    if (!temporary) return std::nullopt;
    s.temporary = *temporary;
    std::error_code ec;
    if (s.target.descriptor < 0 && fs::is_fifo(s.target.path, ec)) {
        s.fifo = detail::openInPlace(s.target, error);  // refused if nobody reads it
        if (s.fifo < 0) {
            detail::discardTemporary(s.temporary);
            return std::nullopt;
        }
    }
    if (isStdout(s.target)) messagesToStderr = true;
    return s;
}

std::optional<fs::path> RunOutputs::stageAndRemember(const std::string& target, bool folder,
                                                     std::string& error) {
    std::optional<Staged> s = stage(target, folder, error);
    if (!s) return std::nullopt;
    const fs::path temporary = s->temporary.path;
    const std::size_t k = staged_.size();
    byIdentity_.emplace(s->identity, k);
    struct stat info {};
    if (::stat(s->target.path.c_str(), &info) == 0)
        byInode_.insert({{info.st_dev, info.st_ino}, k});
    if (folder) folders_.push_back(k);
    staged_.push_back(std::move(*s));
    return temporary;
}

std::optional<fs::path> RunOutputs::file(const std::string& target, std::string& error) {
    return stageAndRemember(target, false, error);
}

std::optional<fs::path> RunOutputs::folder(const std::string& target, std::string& error) {
    return stageAndRemember(target, true, error);
}

std::optional<std::string> RunOutputs::blockedTarget(const Staged& s) const {
    if (s.target.inPlace) return std::nullopt;
    if (!s.folder) return inTheWayOfAFile(s.target.path);
    std::error_code ec;
    if (fs::exists(fs::symlink_status(s.target.path, ec)) && !fs::is_directory(s.target.path, ec))
        return fmt::format("{} is no longer a folder; frames need a folder",
                           s.target.path.string());
    for (const fs::directory_entry& entry : fs::directory_iterator(s.temporary.path, ec)) {
        if (auto why = inTheWayOfAFile(s.target.path / entry.path().filename())) return why;
    }
    if (ec) return fmt::format("cannot read the staged frames: {}", ec.message());
    return std::nullopt;
}

bool RunOutputs::commit(std::string& error) {
    // Every target is checked before any is touched, so that a failure changes nothing.
    for (const Staged& s : staged_) {
        if (const auto why = blockedTarget(s)) {
            error = fmt::format("{}: {}", s.given, *why);
            return false;
        }
    }
    for (Staged& s : staged_) {
        std::string why;
        bool ok = true;
        if (s.folder) {
            std::error_code ec;
            fs::create_directory(s.target.path, ec);
            for (const fs::directory_entry& entry : fs::directory_iterator(s.temporary.path, ec)) {
                const fs::path to = s.target.path / entry.path().filename();
                if (ok && ::rename(entry.path().c_str(), to.c_str()) != 0) {
                    ok = false;
                    why = fmt::format("{}: {}", to.string(), std::strerror(errno));
                }
            }
            if (ec && ok) {
                ok = false;
                why = ec.message();
            }
            detail::discardTemporary(s.temporary);
        } else if (s.fifo >= 0) {
            ok = detail::copyInto(s.temporary.path, s.fifo, why);
            ::close(s.fifo);
            s.fifo = -1;
            detail::discardTemporary(s.temporary);
        } else {
            ok = detail::replaceWith(s.temporary, s.target, why);
        }
        if (!ok) {
            error = fmt::format("{}: {}", s.given, why);
            return false;
        }
    }
    committed_ = true;
    return true;
}

}  // namespace anemone::cli
