// text_words: the text readers' lines (numbered, comments and CR cut, byte order marks),
// words, and numbers (finite decimals only, whole numbers within 64 bits).
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "io/text_words.h"
#include "test_errors.h"
#include "test_files.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using detail::parse_finite;
using detail::parse_integer;
using detail::quoted_text;
using detail::TextLines;
using detail::Words;

using test::TempDir;  // a fresh folder per test

std::vector<std::string> words_of(std::string_view line) {
    Words w(line);
    std::vector<std::string> out;
    std::string_view word;
    while (w.next(word)) out.emplace_back(word);
    return out;
}

TEST(TextWords, LinesAreNumberedWithCommentsAndLineEndsCut) {
    const TempDir dir;
    const std::string p = dir.write("a.txt", "\xEF\xBB\xBF" "first # note\r\n\n  \t\r\n# only a comment\nlast");
    TextLines t(p);
    std::string_view line;
    ASSERT_TRUE(t.next(line));
    EXPECT_EQ(line, "first ");  // the byte order mark and the comment are gone
    EXPECT_EQ(t.number(), 1u);
    ASSERT_TRUE(t.next_nonblank(line));  // blank, whitespace-only and comment-only lines skipped
    EXPECT_EQ(line, "last");
    EXPECT_EQ(t.number(), 5u);
    EXPECT_FALSE(t.next(line));
    // Without comments '#' is kept (PLY's comment lines are words of their own).
    TextLines raw(dir.write("b.txt", "a # b\r\nc"));
    ASSERT_TRUE(raw.next(line, false));
    EXPECT_EQ(line, "a # b");
    // skip_to counts the lines it passes.
    TextLines skip(dir.write("c.txt", "one\ntwo\nthree\n"));
    skip.skip_to(8);  // the start of "three"
    EXPECT_EQ(skip.number(), 2u);
    ASSERT_TRUE(skip.next(line));
    EXPECT_EQ(line, "three");
    EXPECT_EQ(skip.number(), 3u);
}

TEST(TextWords, UnreadableAndUtf16FilesAreErrorsNamingThem) {
    const TempDir dir;
    const std::string missing = dir.file("missing.txt");
    EXPECT_EQ(test::error_of([&] { TextLines t(missing); }), missing + ": cannot open");
    for (const char* bom : {"\xFF\xFE", "\xFE\xFF"}) {
        const std::string p = dir.write("utf16.txt", std::string(bom) + "x");
        EXPECT_EQ(test::error_of([&] { TextLines t(p); }), p + ": the file is UTF-16 text; save it as UTF-8 or ASCII");
    }
}

TEST(TextWords, WordsAreSplitAtAnyWhitespace) {
    EXPECT_EQ(words_of("  a\tbb  \v c\f"), (std::vector<std::string>{"a", "bb", "c"}));
    EXPECT_TRUE(words_of(" \t ").empty());
    Words w("solid  my part ");
    std::string_view word;
    ASSERT_TRUE(w.next(word));
    EXPECT_EQ(word, "solid");
    EXPECT_EQ(w.rest(), "my part ");  // what follows, without its leading whitespace
}

TEST(TextWords, FiniteNumbersOnlyDecimalAndWhole) {
    double v = 0;
    for (const auto& [word, expected] : std::vector<std::pair<std::string, double>>{
             {"0", 0.0}, {"-1.5", -1.5}, {"+2e3", 2000.0}, {"1E-2", 0.01}, {".5", 0.5}, {"5.", 5.0}, {"-0", -0.0}}) {
        EXPECT_TRUE(parse_finite(word, v)) << word;
        EXPECT_EQ(v, expected) << word;
    }
    for (const char* bad : {"", "nan", "inf", "-inf", "1e400", "0x10", "1,5", "1.5x", "e", "--1", "1 2"})
        EXPECT_FALSE(parse_finite(bad, v)) << "'" << bad << "'";
    long long n = 0;
    for (const auto& [word, expected] : std::vector<std::pair<std::string, long long>>{
             {"0", 0}, {"-7", -7}, {"+12", 12}, {"9223372036854775807", std::numeric_limits<long long>::max()}}) {
        EXPECT_TRUE(parse_integer(word, n)) << word;
        EXPECT_EQ(n, expected) << word;
    }
    for (const char* bad : {"", "-", "+", "1.0", "1e3", "0x1", "12a", "9999999999999999999", "99999999999999999999"})
        EXPECT_FALSE(parse_integer(bad, n)) << "'" << bad << "'";
}

TEST(TextWords, QuotedTextEscapesWhatIsNotPrintableAscii) {
    EXPECT_EQ(quoted_text("1.5x"), "'1.5x'");
    EXPECT_EQ(quoted_text(""), "''");
    // An escape sequence (it would clear the terminal), a NUL, a tab, DEL and bytes of 0x80
    // and over (invalid UTF-8 alone; valid UTF-8 is escaped too, byte by byte).
    EXPECT_EQ(quoted_text(std::string_view("\x1b[2J\0\t\x7f\xff\xc3\xa9", 10)),
              "'\\x1b[2J\\x00\\x09\\x7f\\xff\\xc3\\xa9'");
    // At most the limit of bytes, then "...".
    EXPECT_EQ(quoted_text(std::string(50, 'a')), "'" + std::string(40, 'a') + "...'");
    EXPECT_EQ(quoted_text("abcdef", 3), "'abc...'");
    EXPECT_EQ(quoted_text("abc", 3), "'abc'");
}

}  // namespace
}  // namespace uos
