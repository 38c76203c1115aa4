// Lines, words and numbers of the text formats the readers take (internal to the library).
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace uos::detail {

/// @brief The lines of a text file held in memory, numbered from 1.
class TextLines {
public:
    /// @throws uos::Error naming @p path when it cannot be read.
    explicit TextLines(const std::string& path);
    /// The next line (without its end of line and, when @p comments, without a '#' comment);
    /// false at the end of the file.
    bool next(std::string_view& line, bool comments = true);
    /// The next line holding a word (see next); false at the end of the file.
    bool next_nonblank(std::string_view& line, bool comments = true);
    /// Skips the lines that start before byte @p offset (counting them).
    void skip_to(std::uint64_t offset);
    std::uint64_t number() const { return number_; }
    const std::string& text() const { return text_; }

private:
    std::string text_;
    std::size_t at_ = 0;
    std::uint64_t number_ = 0;
};

/// @brief The whitespace-separated words of a line.
class Words {
public:
    explicit Words(std::string_view line) : line_(line) {}
    bool next(std::string_view& word);
    /// What follows the words read so far, without its leading whitespace.
    std::string_view rest() const;

private:
    std::string_view line_;
    std::size_t at_ = 0;
};

/// @brief @p word as a finite number, or false ("nan", "inf", hex and partial words are not).
bool parse_finite(std::string_view word, double& value);

/// @brief @p word as a whole number (an optional sign and decimal digits), or false.
bool parse_integer(std::string_view word, long long& value);

/// @brief @p text from a file in single quotes, for a message: at most @p limit bytes (then
/// "..."), and every byte that is not printable ASCII as \xNN, so that a binary file's bytes
/// neither garble the terminal (escape sequences) nor make the message invalid UTF-8.
std::string quoted_text(std::string_view text, std::size_t limit = 40);

}  // namespace uos::detail
