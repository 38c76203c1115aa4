#include "io/text_words.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "uos/core/error.h"

namespace uos::detail {

TextLines::TextLines(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open");
    text_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path + ": cannot read");
    const auto starts = [&](const char* bom) { return text_.compare(0, std::strlen(bom), bom) == 0; };
    if (starts("\xFE\xFF") || starts("\xFF\xFE"))
        throw Error(path + ": the file is UTF-16 text; save it as UTF-8 or ASCII");
    if (starts("\xEF\xBB\xBF")) at_ = 3;  // a UTF-8 byte order mark
}

bool TextLines::next(std::string_view& line, bool comments) {
    if (at_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', at_);
    if (end == std::string::npos) end = text_.size();
    line = std::string_view(text_).substr(at_, end - at_);
    at_ = end + 1;
    ++number_;
    if (comments) line = line.substr(0, std::min(line.size(), line.find('#')));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
}

void TextLines::skip_to(std::uint64_t offset) {
    std::string_view line;
    while (at_ < offset && next(line, false)) {
    }
}

bool TextLines::next_nonblank(std::string_view& line, bool comments) {
    while (next(line, comments)) {
        std::string_view w;
        if (Words(line).next(w)) return true;
    }
    return false;
}

bool Words::next(std::string_view& word) {
    while (at_ < line_.size() && std::isspace(static_cast<unsigned char>(line_[at_]))) ++at_;
    if (at_ == line_.size()) return false;
    std::size_t end = at_;
    while (end < line_.size() && !std::isspace(static_cast<unsigned char>(line_[end]))) ++end;
    word = line_.substr(at_, end - at_);
    at_ = end;
    return true;
}

std::string_view Words::rest() const {
    std::size_t k = at_;
    while (k < line_.size() && std::isspace(static_cast<unsigned char>(line_[k]))) ++k;
    return line_.substr(k);
}

bool parse_finite(std::string_view word, double& value) {
    if (word.empty() || word.size() > 64) return false;
    for (char c : word)
        if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E'))
            return false;
    const std::string w(word);
    char* end = nullptr;
    value = std::strtod(w.c_str(), &end);
    return end == w.c_str() + w.size() && std::isfinite(value);
}

bool parse_integer(std::string_view word, long long& value) {
    std::size_t k = (!word.empty() && (word[0] == '-' || word[0] == '+')) ? 1 : 0;
    if (k == word.size() || word.size() > 19) return false;
    for (std::size_t i = k; i < word.size(); ++i)
        if (!std::isdigit(static_cast<unsigned char>(word[i]))) return false;
    const std::string w(word);
    errno = 0;
    value = std::strtoll(w.c_str(), nullptr, 10);
    return errno == 0;
}

std::string quoted_text(std::string_view text, std::size_t limit) {
    static const char hex[] = "0123456789abcdef";
    std::string out = "'";
    for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c >= 0x20 && c < 0x7f) {
            out += char(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    if (text.size() > limit) out += "...";
    return out + "'";
}

}  // namespace uos::detail
