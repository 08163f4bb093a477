#include "dempnm/io/json_read.hpp"

#include "dempnm/core/error.hpp"

#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>

namespace dempnm::io {
namespace {

class Parser {
  public:
    Parser(const std::string& t, const std::string& n) : text_(t), name_(n) {}

    JsonValue document() {
        JsonValue v = value();
        skip();
        if (pos_ != text_.size())
            fail("text after the JSON value");
        return v;
    }

  private:
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(name_ + ": malformed JSON at offset " + std::to_string(pos_) + ": " +
                         what);
    }
    void skip() {
        while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' ||
                                       text_[pos_] == '\r' || text_[pos_] == '\t'))
            ++pos_;
    }
    bool eat(char c) {
        skip();
        if (pos_ < text_.size() && text_[pos_] == c) {
            ++pos_;
            return true;
        }
        return false;
    }
    bool word(const char* w) {
        const std::string s(w);
        if (text_.compare(pos_, s.size(), s) == 0) {
            pos_ += s.size();
            return true;
        }
        return false;
    }
    std::string string() {
        if (!eat('"'))
            fail("expected a string");
        std::string out;
        while (pos_ < text_.size() && text_[pos_] != '"') {
            char c = text_[pos_++];
            if (c == '\\') {
                if (pos_ >= text_.size())
                    fail("unterminated escape");
                const char e = text_[pos_++];
                switch (e) {
                case 'n':
                    out += '\n';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case 'b':
                    out += '\b';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'u': {
                    if (pos_ + 4 > text_.size())
                        fail("short \\u escape");
                    const unsigned cp =
                        static_cast<unsigned>(std::stoul(text_.substr(pos_, 4), nullptr, 16));
                    pos_ += 4;
                    if (cp < 0x80) {
                        out += static_cast<char>(cp);
                    } else if (cp < 0x800) {
                        out += static_cast<char>(0xC0 | (cp >> 6));
                        out += static_cast<char>(0x80 | (cp & 0x3F));
                    } else {
                        out += static_cast<char>(0xE0 | (cp >> 12));
                        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
                        out += static_cast<char>(0x80 | (cp & 0x3F));
                    }
                    break;
                }
                default:
                    out += e;
                }
            } else {
                out += c;
            }
        }
        if (pos_ >= text_.size())
            fail("unterminated string");
        ++pos_;
        return out;
    }
    JsonValue value() {
        skip();
        if (pos_ >= text_.size())
            fail("unexpected end");
        JsonValue v;
        const char c = text_[pos_];
        if (c == '{') {
            ++pos_;
            v.type = JsonValue::Type::object;
            if (eat('}'))
                return v;
            do {
                skip();
                std::string key = string();
                if (!eat(':'))
                    fail("expected ':'");
                v.members[key] = value();
            } while (eat(','));
            if (!eat('}'))
                fail("expected ',' or '}'");
        } else if (c == '[') {
            ++pos_;
            v.type = JsonValue::Type::array;
            if (eat(']'))
                return v;
            do
                v.items.push_back(value());
            while (eat(','));
            if (!eat(']'))
                fail("expected ',' or ']'");
        } else if (c == '"') {
            v.type = JsonValue::Type::string;
            v.text = string();
        } else if (word("true")) {
            v.type = JsonValue::Type::boolean;
            v.boolean = true;
        } else if (word("false")) {
            v.type = JsonValue::Type::boolean;
        } else if (word("null")) {
        } else {
            const char* b = text_.data() + pos_;
            const auto [ptr, ec] = std::from_chars(b, text_.data() + text_.size(), v.number);
            if (ec != std::errc() || ptr == b)
                fail("expected a value");
            pos_ += static_cast<std::size_t>(ptr - b);
            v.type = JsonValue::Type::number;
        }
        return v;
    }

    const std::string& text_;
    const std::string& name_;
    std::size_t pos_ = 0;
};

} // namespace

const JsonValue* JsonValue::find(const std::string& path) const {
    const JsonValue* v = this;
    std::size_t start = 0;
    while (v && start <= path.size()) {
        const auto dot = path.find('.', start);
        const std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
        if (v->type != Type::object)
            return nullptr;
        auto it = v->members.find(key);
        v = it == v->members.end() ? nullptr : &it->second;
        if (dot == std::string::npos)
            break;
        start = dot + 1;
    }
    return v;
}

double JsonValue::number_at(const std::string& path) const {
    const JsonValue* v = find(path);
    return v && v->type == Type::number ? v->number : std::numeric_limits<double>::quiet_NaN();
}

JsonValue parse_json(const std::string& text, const std::string& name) {
    return Parser(text, name).document();
}

JsonValue read_json_file(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in)
        throw InputError(path.string() + ": cannot open");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_json(ss.str(), path.string());
}

} // namespace dempnm::io
