#include "outputs.hpp"

#include <fmt/format.h>

#include <csignal>

#include "io/replace_file.hpp"

namespace anemone::cli {
namespace fs = std::filesystem;

namespace {

extern "C" void removeTemporariesAndDie(int signal) {
    detail::TemporaryRegistry::instance().removeAllFromSignalHandler();
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

}  // namespace

void installTemporaryCleanup() {
    (void)detail::TemporaryRegistry::instance();  // constructed here, not in the handler
    struct sigaction action {};
    action.sa_handler = removeTemporariesAndDie;
    sigemptyset(&action.sa_mask);
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(signal, &action, nullptr);
}

RunOutputs::RunOutputs(std::vector<fs::path> inputs) : inputs_(std::move(inputs)) {}

RunOutputs::~RunOutputs() {
    for (const Staged& s : staged_) {
        if (s.fifo >= 0) ::close(s.fifo);
        if (!committed_) detail::discardTemporary(s.temporary);
    }
}

std::optional<std::string> RunOutputs::refusal(const fs::path& target, bool folder) const {
    if (target.empty() || target.filename().empty()) return "an output needs a file name";
    std::error_code ec;
    const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    if (!fs::is_directory(parent, ec)) {
        return ec && ec != std::errc::no_such_file_or_directory
                   ? fmt::format("cannot use the folder {}: {}", parent.string(), ec.message())
                   : fmt::format("the folder {} does not exist; create it first", parent.string());
    }
    const fs::file_status status = fs::status(target, ec);
    if (ec && ec != std::errc::no_such_file_or_directory) {
        return fmt::format("cannot use this path: {}", ec.message());
    }
    if (fs::exists(status)) {
        if (!folder && fs::is_directory(status))
            return "this is a folder; give a file name (or a folder output where allowed)";
        if (folder && !fs::is_directory(status))
            return "a file of that name exists; frames need a folder";
        for (const fs::path& input : inputs_) {
            if (fs::equivalent(target, input, ec) && !ec) {
                return fmt::format(
                    "this is one of the run's inputs ({}); writing it would destroy "
                    "it: choose another output name",
                    input.string());
            }
        }
    }
    for (const Staged& s : staged_) {
        if (s.target == target || (fs::exists(status) && fs::equivalent(s.target, target, ec)))
            return "the same file is given for two outputs";
    }
    return std::nullopt;
}

std::optional<fs::path> RunOutputs::file(const std::string& target, std::string& error) {
    if (const auto why = refusal(target, false)) {
        error = *why;
        return std::nullopt;
    }
    Staged s{target, detail::temporaryBeside(target), false};
    std::error_code ec;
    if (fs::is_fifo(target, ec)) {
        s.fifo = detail::openSpecialForWriting(target, error);  // refused if nobody reads it
        if (s.fifo < 0) {
            detail::discardTemporary(s.temporary);
            return std::nullopt;
        }
    }
    staged_.push_back(s);
    return s.temporary;
}

std::optional<fs::path> RunOutputs::folder(const std::string& target, std::string& error) {
    if (const auto why = refusal(target, true)) {
        error = *why;
        return std::nullopt;
    }
    Staged s{target, detail::temporaryBeside(target), true};
    std::error_code ec;
    if (!fs::create_directory(s.temporary, ec)) {
        error =
            fmt::format("cannot create a folder beside it: {}", ec ? ec.message() : "it exists");
        detail::discardTemporary(s.temporary);
        return std::nullopt;
    }
    staged_.push_back(s);
    return s.temporary;
}

bool RunOutputs::commit(std::string& error) {
    for (Staged& s : staged_) {
        std::string why;
        bool ok = true;
        if (s.folder) {
            std::error_code ec;
            fs::create_directories(s.target, ec);
            for (const fs::directory_entry& entry : fs::directory_iterator(s.temporary, ec)) {
                ok = ok &&
                     detail::replaceWith(entry.path(), s.target / entry.path().filename(), why);
            }
            if (ec) {
                ok = false;
                why = ec.message();
            }
            detail::discardTemporary(s.temporary);
        } else if (s.fifo >= 0) {
            ok = detail::copyInto(s.temporary, s.fifo, why);
            ::close(s.fifo);
            s.fifo = -1;
            detail::discardTemporary(s.temporary);
        } else {
            ok = detail::replaceWith(s.temporary, s.target, why);
        }
        if (!ok) {
            error = fmt::format("{}: {}", s.target.string(), why);
            return false;
        }
    }
    committed_ = true;
    return true;
}

}  // namespace anemone::cli
