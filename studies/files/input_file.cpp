#include "studies/files/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "studies/files/input_error.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

std::string file_type_name(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string errno_problem(int err) {
  switch (err) {
    case ENOENT:
      return "no such file";
    case ENOTDIR:
      return "no such file (a component of the path is not a directory)";
    case ENAMETOOLONG:
      return "a file name too long for the system";
    case EACCES:
      return "a file that is not readable (permission denied)";
    case ELOOP:
      return "too many symbolic links";
    default:
      return std::strerror(err);
  }
}

std::string size_text(std::size_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

// JSON has no NaN or Infinity, but people write them, and a number too large for a double (1e999)
// would be a parse error without a path. Such literals become marker strings
// (kNonFiniteMarker) so that validation reports them at their JSON path.
std::string mark_non_finite_literals(const std::string& text) {
  static const char* literals[] = {"-Infinity", "+Infinity", "Infinity", "-NaN", "NaN",
                                   "-inf",      "inf",       "-nan",     "nan"};
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size())
        out += text[++i];
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    if ((c == '-' || std::isdigit(static_cast<unsigned char>(c))) &&
        (i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1])))) {
      std::size_t j = i + 1;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.' ||
                                 text[j] == 'e' || text[j] == 'E' || text[j] == '+' || text[j] == '-'))
        ++j;
      const std::string token = text.substr(i, j - i);
      if (token != "-" && std::isinf(std::strtod(token.c_str(), nullptr))) {
        out += std::string("\"\\u0001") + (kNonFiniteMarker + 1) + token + "\"";
        i = j - 1;
        continue;
      }
    }
    bool replaced = false;
    for (const char* lit : literals) {
      const std::size_t n = std::char_traits<char>::length(lit);
      const bool boundary_after =
          i + n >= text.size() || !std::isalnum(static_cast<unsigned char>(text[i + n]));
      const bool boundary_before = i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1]));
      if (boundary_before && boundary_after && text.compare(i, n, lit) == 0) {
        out += std::string("\"\\u0001") + (kNonFiniteMarker + 1) + lit + "\"";
        i += n - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

// Builds the document like nlohmann's own DOM parser, and refuses duplicate keys and nesting deeper
// than kMaxJsonDepth as it goes (the parser itself is iterative: nothing here recurses).
class LimitedDomBuilder {
 public:
  explicit LimitedDomBuilder(json& root) : root_(root) {}

  bool null() { return add(nullptr); }
  bool boolean(bool v) { return add(v); }
  bool number_integer(json::number_integer_t v) { return add(v); }
  bool number_unsigned(json::number_unsigned_t v) { return add(v); }
  bool number_float(json::number_float_t v, const std::string&) { return add(v); }
  bool string(std::string& v) { return add(std::move(v)); }
  bool binary(json::binary_t& v) { return add(json::binary(std::move(v))); }

  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(std::string& k) {
    Frame& f = stack_.back();
    if (f.node->contains(k)) {
      issue_ = InputIssue{pointer() + "/" + escape_pointer_token(k), "each key once in an object",
                          "the key '" + (k.size() > 60 ? k.substr(0, 57) + "..." : k) + "' twice"};
      return false;
    }
    f.key = k;
    return true;
  }

  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    error_position_ = position;
    error_text_ = e.what();
    return false;
  }

  std::optional<InputIssue> issue_;
  std::size_t error_position_ = 0;
  std::string error_text_;

 private:
  struct Frame {
    json* node;
    std::string key;  // objects: the key of the value being read
  };

  // The JSON pointer of the container being read.
  std::string pointer() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
      const Frame& f = stack_[i];
      p += "/" + (f.node->is_object() ? escape_pointer_token(f.key) : std::to_string(f.node->size() - 1));
    }
    return p;
  }

  json* slot() {
    if (stack_.empty()) return &root_;
    Frame& f = stack_.back();
    if (f.node->is_array()) {
      f.node->push_back(nullptr);
      return &f.node->back();
    }
    return &(*f.node)[f.key];
  }

  template <class V>
  bool add(V&& v) {
    *slot() = json(std::forward<V>(v));
    return true;
  }

  bool open(json empty) {
    if (static_cast<int>(stack_.size()) >= kMaxJsonDepth) {
      json* s = slot();  // so that pointer() names this value
      *s = std::move(empty);
      stack_.push_back({s, ""});
      issue_ = InputIssue{pointer(),
                          "at most " + std::to_string(kMaxJsonDepth) + " levels of nested arrays and objects",
                          "deeper nesting"};
      return false;
    }
    json* s = slot();
    *s = std::move(empty);
    stack_.push_back({s, ""});
    return true;
  }

  bool close() {
    stack_.pop_back();
    return true;
  }

  json& root_;
  std::vector<Frame> stack_;
};

}  // namespace

bool path_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string read_input_file(const std::string& path, const std::string& what) {
  auto refuse = [&](const std::string& found) { return InputError(path, InputIssue{"", what, found}); };
  if (path.empty()) throw refuse("an empty file name");
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the type is then checked on the open file,
  // so a file swapped after a check cannot slip through.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw refuse(errno_problem(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw refuse(errno_problem(errno));
  if (!S_ISREG(st.st_mode)) throw refuse(file_type_name(st.st_mode) + " (a regular file is needed)");
  if (static_cast<std::uint64_t>(st.st_size) > kMaxInputFileBytes)
    throw refuse("a file of " + std::to_string(st.st_size) + " bytes (the limit is " +
                 size_text(kMaxInputFileBytes) + ")");
  std::string bytes;
  bytes.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  for (;;) {
    if (got == bytes.size()) {
      if (bytes.size() >= kMaxInputFileBytes) break;
      bytes.resize(std::min(kMaxInputFileBytes, bytes.size() + 65536));  // the file grew while we read
    }
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw refuse(errno_problem(errno));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

json parse_json_text(const std::string& text, const std::string& source) {
  const std::string marked = mark_non_finite_literals(text);
  json root;
  LimitedDomBuilder builder(root);
  if (json::sax_parse(marked, &builder, json::input_format_t::json, true, false)) return root;
  if (builder.issue_) throw InputError(source, *builder.issue_);
  // Report the position in the text as line:column.
  std::size_t line = 1, column = 1;
  const std::size_t end =
      std::min<std::size_t>(builder.error_position_ > 0 ? builder.error_position_ - 1 : 0, marked.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (marked[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  std::string what = builder.error_text_;
  if (auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
  if (what.size() > 200) what = what.substr(0, 197) + "...";
  throw InputError(source, InputIssue{"", "well-formed JSON",
                                      "a syntax error near line " + std::to_string(line) + ", column " +
                                          std::to_string(column) + " (" + what + ")"});
}

json load_json_file(const std::string& path) {
  return parse_json_text(read_input_file(path), path);
}

}  // namespace beamride::studies
