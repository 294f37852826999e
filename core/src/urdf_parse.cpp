// The URDF XML guard and parser behind load_urdf (see urdf_parse.hpp).

#include "urdf_parse.hpp"

#include <console_bridge/console.h>
#include <pthread.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cctype>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace slithers::model::detail {

namespace {


/// Collects urdfdom's console_bridge messages while one parse runs, so that they end up in the
/// returned error instead of on stderr.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors_.push_back(text);
    } else if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      warnings_.push_back(text);
    }
  }
  std::string summary() const {
    const auto& msgs = errors_.empty() ? warnings_ : errors_;
    std::string out;
    for (const auto& m : msgs) {
      if (!out.empty()) out += "; ";
      out += m;
    }
    return out;
  }

 private:
  std::vector<std::string> errors_;
  std::vector<std::string> warnings_;
};

/// Parses with urdfdom. console_bridge's output handler is process-global, hence the mutex.
/// urdfdom links each joint's parent to its child (shared_ptr) before it has checked the whole
/// file: joints that form a cycle (a joint from a link to itself, or links that are each other's
/// parents) then leak, even when urdfdom rejects the file for another reason. Found by the
/// fuzz target tests/fuzz/fuzz_urdf.cpp. The same XML parser (tinyxml) reads the joints first;
/// text it cannot read is left to urdfdom's own messages. Linear: each link is left once.
Status check_joint_cycles(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (robot == nullptr) return Status::Ok();
  std::map<std::string, std::vector<std::string>> children;  // parent link -> child links
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* p = parent != nullptr ? parent->Attribute("link") : nullptr;
    const char* c = child != nullptr ? child->Attribute("link") : nullptr;
    if (p != nullptr && c != nullptr) children[p].emplace_back(c);
  }
  // Depth-first search without recursion; 1 = on the current path, 2 = done.
  std::map<std::string, int> state;
  for (const auto& entry : children) {
    if (state[entry.first] != 0) continue;
    std::vector<std::pair<std::string, std::size_t>> stack = {{entry.first, 0}};
    state[entry.first] = 1;
    while (!stack.empty()) {
      auto& [link, next] = stack.back();
      const auto it = children.find(link);
      if (it == children.end() || next >= it->second.size()) {
        state[link] = 2;
        stack.pop_back();
        continue;
      }
      const std::string child = it->second[next++];
      int& s = state[child];
      if (s == 1) {
        return invalid_argument("urdf: malformed URDF: link '" + child +
                                "' is its own ancestor (the joints form a cycle)");
      }
      if (s == 0) {
        s = 1;
        stack.emplace_back(child, 0);
      }
    }
  }
  return Status::Ok();
}

/// tinyxml parses nested elements recursively (TiXmlElement::Parse -> ReadValue -> Parse): 50 000
/// levels of `<a x="/>">` (700 kB) or 100 000 of `<a>` overflowed a thread's stack. A URDF nests
/// about 4 deep. XmlDepthScan computes, without recursion, the depth tinyxml 2.6 reaches on the
/// same text, following its lexical rules rather than the XML specification's where they differ
/// (its recursion is what is bounded):
///  - start tags with attribute values in '...' or "..." (a '>' or '/>' inside one ends nothing),
///    unquoted values up to white space, '/' or '>'; `<x/>` is empty;
///  - comments <!-- ... -->, CDATA <![CDATA[ ... ]]>, the declaration <?xml ... ?> (whose
///    version/encoding/standalone values are quoted), and every other `<!...` (DOCTYPE, also with an
///    internal subset) or `<?...` (processing instructions), which tinyxml ends at the first '>';
///  - in UTF-8 mode (a byte order mark, or a declaration with encoding UTF-8 or none) text and
///    quoted values advance by whole UTF-8 sequences, whose lead byte tells the length (a lead byte
///    can hide a quote or '<' behind it), and byte order marks count as white space.
/// Where tinyxml stops with an error, the scan stops too: nothing after it is parsed.
class XmlDepthScan {
 public:
  static constexpr int kMaxDepth = 1000;

  /// tinyxml reads the text as a C string: up to the first NUL (parse() refuses NULs).
  explicit XmlDepthScan(std::string_view xml) : x_(xml.substr(0, xml.find('\0'))) {}

  Status run() {
    if (x_.substr(0, kUtf8Bom.size()) == kUtf8Bom) utf8_ = mode_set_ = true;
    while (i_ < x_.size()) {
      if (x_[i_] != '<') {
        if (!skip_text()) return Status::Ok();
        continue;
      }
      if (at("</")) {  // tinyxml: the end tag of the innermost element (at the top: an unknown node)
        if (depth_ > 0) --depth_;
        skip_past(">");
        continue;
      }
      if (at("<?xml", true)) {
        if (declaration()) continue;
        if (encoding_reference_) {
          return invalid_argument("urdf: malformed URDF: the XML declaration's encoding uses a character reference; "
                                  "write it out (encoding=\"UTF-8\")");
        }
        return Status::Ok();
      }
      if (at("<!--")) {
        i_ += 4;
        skip_past("-->");
        continue;
      }
      if (at("<![CDATA[")) {
        i_ += 9;
        skip_past("]]>");
        continue;
      }
      if (i_ + 1 < x_.size() && (alpha(x_[i_ + 1]) || x_[i_ + 1] == '_')) {
        ++i_;
        const Tag t = start_tag();
        if (t == Tag::kError) return Status::Ok();
        if (t == Tag::kOpen && ++depth_ > kMaxDepth) {
          return invalid_argument("urdf: malformed URDF: elements nested more than " + std::to_string(kMaxDepth) +
                                  " deep");
        }
        continue;
      }
      skip_past(">");  // <!DOCTYPE ...>, <?pi ...>, "< x": tinyxml's unknown node, up to the first '>'
    }
    return Status::Ok();
  }

 private:
  enum class Tag { kOpen, kEmpty, kError };

  // tinyxml's character classes: bytes >= 127 are letters (UTF-8), the C locale below.
  static bool alpha(char c) {
    const auto b = static_cast<unsigned char>(c);
    return b >= 127 || std::isalpha(b) != 0;
  }
  static bool name_char(char c) {
    const auto b = static_cast<unsigned char>(c);
    return b >= 127 || std::isalnum(b) != 0 || c == '_' || c == '-' || c == '.' || c == ':';
  }
  static bool space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

  bool at(std::string_view s, bool ignore_case = false) const {
    if (x_.size() - i_ < s.size()) return false;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const char c = x_[i_ + k];
      if (ignore_case ? std::tolower(static_cast<unsigned char>(c)) != s[k] : c != s[k]) return false;
    }
    return true;
  }
  void skip_past(std::string_view end) {
    const std::size_t p = x_.find(end, i_);
    i_ = p == std::string_view::npos ? x_.size() : p + end.size();
  }
  /// One character of text or of a quoted value (tinyxml's GetChar): a whole UTF-8 sequence in
  /// UTF-8 mode (utf8ByteTable: C2-DF 2, E0-EF 3, F0-F4 4 bytes), else one byte; a numeric
  /// character reference `&#...;` / `&#x...;` as far as tinyxml's GetEntity reads it: to the next
  /// ';', valid when the digits back from it to the nearest '#' / 'x' are (so it can span a quote
  /// or a '<'). False where tinyxml fails.
  bool next_char() {
    const auto b = static_cast<unsigned char>(x_[i_]);
    std::size_t len = 1;
    if (utf8_) {
      if (b >= 0xC2 && b <= 0xDF) len = 2;
      else if (b >= 0xE0 && b <= 0xEF) len = 3;
      else if (b >= 0xF0 && b <= 0xF4) len = 4;
    }
    if (len == 1 && b == '&' && x_.size() - i_ > 2 && x_[i_ + 1] == '#') {
      const bool hex = x_[i_ + 2] == 'x';
      if (hex && x_.size() - i_ == 3) return false;
      const std::size_t semi = x_.find(';', i_ + (hex ? 3 : 2));
      if (semi == std::string_view::npos) return false;
      for (std::size_t q = semi - 1; x_[q] != (hex ? 'x' : '#'); --q) {
        if (!(hex ? std::isxdigit(static_cast<unsigned char>(x_[q])) : std::isdigit(static_cast<unsigned char>(x_[q])))) {
          return false;
        }
      }
      i_ = semi + 1;
      return true;
    }
    i_ = std::min(x_.size(), i_ + len);
    return true;
  }
  /// tinyxml's SkipWhiteSpace: in UTF-8 mode byte order marks (EF BB BF, EF BF BE, EF BF BF) too.
  void skip_space() {
    while (i_ < x_.size()) {
      if (utf8_ && x_.size() - i_ >= 3 && x_[i_] == '\xEF' &&
          ((x_[i_ + 1] == '\xBB' && x_[i_ + 2] == '\xBF') ||
           (x_[i_ + 1] == '\xBF' && (x_[i_ + 2] == '\xBE' || x_[i_ + 2] == '\xBF')))) {
        i_ += 3;
      } else if (space(x_[i_])) {
        ++i_;
      } else {
        break;
      }
    }
  }
  /// Text up to the next '<'. False where tinyxml fails.
  bool skip_text() {
    while (i_ < x_.size() && x_[i_] != '<') {
      if (!next_char()) return false;
    }
    return true;
  }
  /// After a start tag's name or a declaration's name: `name = value`. False: tinyxml fails here.
  bool attribute(std::string* value) {
    if (i_ >= x_.size() || !(alpha(x_[i_]) || x_[i_] == '_')) return false;
    while (i_ < x_.size() && name_char(x_[i_])) ++i_;
    skip_space();
    if (i_ >= x_.size() || x_[i_] != '=') return false;
    ++i_;
    skip_space();
    if (i_ >= x_.size()) return false;
    const char q = x_[i_];
    const std::size_t first = i_ + 1;
    if (q == '"' || q == '\'') {
      ++i_;
      while (i_ < x_.size() && x_[i_] != q) {
        if (!next_char()) return false;
      }
      if (i_ >= x_.size()) return false;
      if (value != nullptr) *value = std::string(x_.substr(first, i_ - first));
      ++i_;
      return i_ < x_.size();
    }
    while (i_ < x_.size() && !space(x_[i_]) && x_[i_] != '/' && x_[i_] != '>') {
      if (x_[i_] == '"' || x_[i_] == '\'') return false;
      ++i_;
    }
    return i_ < x_.size();
  }
  /// At the first byte after '<' of a start tag.
  Tag start_tag() {
    skip_space();
    if (i_ >= x_.size() || !(alpha(x_[i_]) || x_[i_] == '_')) return Tag::kError;
    while (i_ < x_.size() && name_char(x_[i_])) ++i_;
    while (true) {
      skip_space();
      if (i_ >= x_.size()) return Tag::kError;
      if (x_[i_] == '/') {
        ++i_;
        if (i_ >= x_.size() || x_[i_] != '>') return Tag::kError;
        ++i_;
        return Tag::kEmpty;
      }
      if (x_[i_] == '>') {
        ++i_;
        return Tag::kOpen;
      }
      if (!attribute(nullptr)) return Tag::kError;
    }
  }
  /// At "<?xml". The encoding a top-level declaration names sets the mode of the rest (tinyxml:
  /// none, UTF-8 or UTF8: UTF-8; anything else: legacy, one byte per character).
  bool declaration() {
    i_ += 5;
    std::optional<std::string> encoding;
    while (i_ < x_.size()) {
      if (x_[i_] == '>') {
        ++i_;
        if (depth_ == 0 && !mode_set_) {
          mode_set_ = true;
          std::string e = encoding.value_or("");
          for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
          if (e.empty() || e.rfind("utf-8", 0) == 0 || e.rfind("utf8", 0) == 0) utf8_ = true;
        }
        return true;
      }
      skip_space();
      if (at("version", true) || at("standalone", true)) {
        if (!attribute(nullptr)) return false;
      } else if (at("encoding", true)) {
        std::string v;
        if (!attribute(&v)) return false;
        // tinyxml decodes character references before it compares: refused rather than guessed.
        if (v.find('&') != std::string::npos) {
          encoding_reference_ = true;
          return false;
        }
        encoding = v;
      } else {
        while (i_ < x_.size() && x_[i_] != '>' && !space(x_[i_])) ++i_;
      }
    }
    return false;
  }

  std::string_view x_;
  std::size_t i_ = 0;
  int depth_ = 0;
  bool utf8_ = false;      // tinyxml's TIXML_ENCODING_UTF8 (else UNKNOWN/LEGACY: one byte a character)
  bool mode_set_ = false;  // a byte order mark or a top-level declaration has chosen the mode
  bool encoding_reference_ = false;
};

/// Stack of the thread that runs the parsers: tinyxml at the depth XmlDepthScan allows (1000)
/// needs well under 1 MiB, whatever the caller's stack (a gRPC thread's) is.
constexpr std::size_t kParseStackBytes = 8u << 20;

/// Runs `fn` on a thread of its own with a stack of `bytes` and waits for it (exceptions are
/// passed back). If no such thread can be made, `fn` runs on the caller's.
template <typename F>
void run_with_stack(std::size_t bytes, F& fn) {
  struct Job {
    F* fn;
    std::exception_ptr error;
  } job{&fn, nullptr};
  void* (*body)(void*) = [](void* p) -> void* {
    auto* j = static_cast<Job*>(p);
    try {
      (*j->fn)();
    } catch (...) {
      j->error = std::current_exception();
    }
    return nullptr;
  };
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) == 0) {
    pthread_t thread;
    const bool started = pthread_attr_setstacksize(&attr, bytes) == 0 && pthread_create(&thread, &attr, body, &job) == 0;
    pthread_attr_destroy(&attr);
    if (started) {
      pthread_join(thread, nullptr);
      if (job.error) std::rethrow_exception(job.error);
      return;
    }
  }
  fn();
}

/// check_joint_cycles and urdfdom on text XmlDepthScan has passed (NUL-padded: parse_urdf_xml()).
Result<urdf::ModelInterfaceSharedPtr> parse_here(const std::string& xml) {
  if (const Status st = check_joint_cycles(xml); !st.ok()) return st.error();
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CapturingHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception_text = e.what();
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  if (model) return model;
  std::string detail = handler.summary();
  if (!exception_text.empty()) detail += (detail.empty() ? "" : "; ") + exception_text;
  if (detail.empty()) detail = "urdfdom could not parse it";
  return invalid_argument("urdf: malformed URDF: " + detail);
}

/// parse_here on a thread whose stack is sized for the depth bound (kParseStackBytes).
/// tinyxml reads a C string and its GetChar steps over a whole UTF-8 sequence even where the text
/// ends (or has a NUL) inside it: it would read past the terminator, or past a NUL into text
/// that XmlDepthScan never saw. So a NUL is refused, and NUL padding keeps tinyxml in the buffer.
}  // namespace

Result<urdf::ModelInterfaceSharedPtr> parse_urdf_xml(const std::string& xml) {
  if (const auto nul = xml.find('\0'); nul != std::string::npos) {
    return invalid_argument("urdf: malformed URDF: NUL byte at offset " + std::to_string(nul));
  }
  if (const Status st = XmlDepthScan(xml).run(); !st.ok()) return st.error();
  std::string padded = xml;
  padded.append(4, '\0');
  std::optional<Result<urdf::ModelInterfaceSharedPtr>> out;
  auto job = [&] { out.emplace(parse_here(padded)); };
  run_with_stack(kParseStackBytes, job);
  return std::move(*out);
}

}  // namespace slithers::model::detail
