#include "toml_nesting.hpp"

#include <vector>

namespace anemone::detail {
namespace {

class NestingScanner {
public:
    NestingScanner(std::string_view text, std::size_t maxDepth) : text_(text), max_(maxDepth) {}

    std::optional<NestingProblem> run() {
        while (at_ < text_.size() && !problem_) {
            if (stack_.empty() && lineStart_) {
                startLine();
            } else {
                valueCharacter();
            }
        }
        return problem_;
    }

private:
    // A container open in a value: an array or an inline table, with the depth its elements
    // (and, for a table, its keys) start from, and the depth to return to when it closes.
    struct Open {
        bool table;
        std::size_t inside, outside;
    };

    [[nodiscard]] char peek(std::size_t ahead = 0) const {
        return at_ + ahead < text_.size() ? text_[at_ + ahead] : '\0';
    }
    void advance() {
        if (peek() == '\n') {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        ++at_;
    }
    void check(std::size_t depth) {
        if (depth > max_ && !problem_) problem_ = NestingProblem{line_, column_, depth};
    }
    void skipBlanks() {
        while (peek() == ' ' || peek() == '\t') advance();
    }
    void skipComment() {
        while (at_ < text_.size() && peek() != '\n') advance();
    }

    /// Any of the four string forms, from its opening quote to past its closing one.
    void skipString() {
        const char quote = peek();
        const bool multiLine = peek(1) == quote && peek(2) == quote;
        const std::size_t quotes = multiLine ? 3 : 1;
        for (std::size_t k = 0; k < quotes; ++k) advance();
        while (at_ < text_.size()) {
            if (quote == '"' && peek() == '\\') {
                advance();
                advance();
                continue;
            }
            if (!multiLine && peek() == '\n') return;  // unterminated: the parser says so
            if (peek() == quote && (!multiLine || (peek(1) == quote && peek(2) == quote))) {
                for (std::size_t k = 0; k < quotes; ++k) advance();
                return;
            }
            advance();
        }
    }

    /// A key (bare, quoted, dotted) up to `stop`, below `base` levels; returns how many levels
    /// it adds, checked at each dot (so that a problem is placed where the limit is passed).
    std::size_t keyLevels(char stop, std::size_t base) {
        std::size_t levels = 1;
        check(base + levels);
        while (at_ < text_.size() && peek() != stop && peek() != '\n' && !problem_) {
            if (peek() == '"' || peek() == '\'') {
                skipString();
                continue;
            }
            if (peek() == '.') check(base + ++levels);
            advance();
        }
        return levels;
    }

    /// At the start of a line outside every value: a table header, a key = value, or nothing.
    void startLine() {
        lineStart_ = false;
        skipBlanks();
        const char c = peek();
        if (c == '\n') {
            advance();
            lineStart_ = true;
        } else if (c == '#') {
            skipComment();
        } else if (c == '[') {
            const bool arrayOfTables = peek(1) == '[';
            advance();
            if (arrayOfTables) advance();
            header_ = keyLevels(']', arrayOfTables ? 1 : 0) + (arrayOfTables ? 1 : 0);
            skipComment();
        } else if (c != '\0') {
            depth_ = header_ + keyLevels('=', header_);
            if (peek() == '=') advance();
        }
    }

    /// One step through a value: strings and comments are skipped, brackets open and close.
    void valueCharacter() {
        const char c = peek();
        if (c == '"' || c == '\'') {
            skipString();
        } else if (c == '#') {
            skipComment();
        } else if (c == '[' || c == '{') {
            advance();
            stack_.push_back({c == '{', depth_ + 1, depth_});
            depth_ += 1;
            check(depth_);
            if (c == '{') inlineKey();
        } else if (c == ']' || c == '}') {
            advance();
            if (!stack_.empty()) {
                depth_ = stack_.back().outside;
                stack_.pop_back();
            }
        } else if (c == ',') {
            advance();
            if (!stack_.empty()) {
                depth_ = stack_.back().inside;
                if (stack_.back().table) inlineKey();
            }
        } else {
            if (c == '\n' && stack_.empty()) lineStart_ = true;
            advance();
        }
    }

    /// The key of an inline table's entry, up to its '='.
    void inlineKey() {
        skipBlanks();
        if (peek() == '}') return;
        depth_ = stack_.back().inside + keyLevels('=', stack_.back().inside - 1) - 1;
        if (peek() == '=') advance();
    }

    std::string_view text_;
    std::size_t max_;
    std::size_t at_ = 0, line_ = 1, column_ = 1;
    bool lineStart_ = true;
    std::size_t header_ = 0, depth_ = 0;
    std::vector<Open> stack_;
    std::optional<NestingProblem> problem_;
};

}  // namespace

std::optional<NestingProblem> findExcessiveNesting(std::string_view text, std::size_t maxDepth) {
    return NestingScanner(text, maxDepth).run();
}

}  // namespace anemone::detail
