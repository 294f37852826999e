/// @file urdf.cpp
/// load_urdf: a URDF chain (parsed by urdfdom) -> RobotModel (screw axes in the base-link frame).
///
/// Import rules:
///  - The chain runs from base_link down the kinematic tree to tip_link. base_link defaults to the
///    URDF's root link; tip_link defaults to the end of the longest chain below base_link, where
///    "longest" means the most revolute/continuous/prismatic joints, then the most joints of any
///    type. Tied chains with the same moving joints (differing only in fixed frames at the end)
///    resolve to the greatest link name (tool0 over ee_link in a UR URDF); tied chains with
///    different joints (two arms, two fingers) are ambiguous and rejected: the user names tip_link.
///  - Fixed joints are folded into the transforms: base_T_link accumulates every joint origin.
///  - Moving joints become space-form screws at q = 0 ([MR] §4.1.1), rows [omega; v]: with
///    base_T_joint = (R, p) the joint frame (= child link frame at q = 0) and a the unit axis in
///    that frame, w = R a; revolute/continuous S = (w, -w x p) ([MR] Eq. (4.15)); prismatic
///    S = (0, w). URDF axes that are not unit length are normalised (as KDL does).
///  - The home pose M = base_T_tip at q = 0.
///  - Limits: revolute/prismatic position bounds from <limit lower upper>; continuous: none.
///    Velocity bound [-velocity, velocity] from <limit velocity>; velocity="0" (a common
///    placeholder) and a missing <limit> on a continuous joint mean no velocity bound.
///  - Mimic, floating, planar joints inside the chain are rejected; outside it they are ignored.

#include "slithers/core/model/urdf.hpp"

#include "slithers/core/io/file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#ifdef SLITHERS_HAVE_URDFDOM
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <pthread.h>

#include <exception>
#include <mutex>
#include <optional>
#endif

namespace slithers::model {

namespace {

/// A UTF-8 byte order mark some editors write before the XML declaration.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

bool looks_like_xml(std::string_view text) {
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) != 0) continue;
    return c == '<';
  }
  return false;
}

#ifdef SLITHERS_HAVE_URDFDOM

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

/// check_joint_cycles and urdfdom on text XmlDepthScan has passed (NUL-padded: parse()).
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
Result<urdf::ModelInterfaceSharedPtr> parse(const std::string& xml) {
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

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

bool is_moving(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

lie::SE3 to_se3(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return {q, lie::Vec3(pose.position.x, pose.position.y, pose.position.z)};
}

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

/// Deepest leaves below `link` by (moving joints, joints); ties are all kept.
struct TipSearch {
  int best_moving = -1;
  int best_depth = -1;
  std::vector<std::string> best;

  /// Without recursion: a URDF may hold a chain deeper than the stack (fuzz_urdf: 30 000 links
  /// in 4 MB overflowed it). Children are visited in the order of a recursive walk.
  void visit(const urdf::Link& start, int moving0, int depth0) {
    struct Item {
      const urdf::Link* link;
      int moving;
      int depth;
    };
    std::vector<Item> stack = {{&start, moving0, depth0}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const urdf::Link& link = *item.link;
      if (link.child_links.empty()) {
        if (item.moving > best_moving || (item.moving == best_moving && item.depth > best_depth)) {
          best_moving = item.moving;
          best_depth = item.depth;
          best.clear();
        }
        if (item.moving == best_moving && item.depth == best_depth) best.push_back(link.name);
        continue;
      }
      for (auto c = link.child_links.rbegin(); c != link.child_links.rend(); ++c) {
        const auto& child = *c;
        if (!child) continue;
        const int m = child->parent_joint && is_moving(*child->parent_joint) ? 1 : 0;
        stack.push_back({child.get(), item.moving + m, item.depth + 1});
      }
    }
  }
};

Result<std::vector<Variable>> base_variables(const UrdfImportOptions& options) {
  std::vector<std::string> names;
  std::vector<Interval> defaults;
  constexpr double kPi = 3.14159265358979323846;
  switch (options.base_kind) {
    case BaseKind::kFixed:
      break;
    case BaseKind::kDifferentialDrive:
      names = {"base_omega", "base_v"};
      defaults = {{-kPi, kPi}, {-1.0, 1.0}};
      break;
    case BaseKind::kHolonomic:
      names = {"base_omega", "base_vx", "base_vy"};
      defaults = {{-kPi, kPi}, {-1.0, 1.0}, {-1.0, 1.0}};
      break;
  }
  const std::size_t n = names.size();
  std::string order;
  for (const auto& nm : names) order += (order.empty() ? "" : ", ") + nm;
  const std::string kind(to_string(options.base_kind));
  if (!options.base_velocity.empty() && options.base_velocity.size() != n) {
    return invalid_field("base_velocity", "expected " + std::to_string(n) + " intervals" +
                            (n ? " (" + order + ")" : "") + " for base kind " + kind + ", got " +
                            std::to_string(options.base_velocity.size()));
  }
  if (!options.base_max_acceleration.empty() && options.base_max_acceleration.size() != n) {
    return invalid_field("base_max_acceleration", "expected " + std::to_string(n) + " values" +
                            (n ? " (" + order + ")" : "") + " for base kind " + kind + ", got " +
                            std::to_string(options.base_max_acceleration.size()));
  }
  std::vector<Variable> vars(n);
  for (std::size_t i = 0; i < n; ++i) {
    vars[i].name = names[i];
    vars[i].velocity = options.base_velocity.empty() ? defaults[i] : options.base_velocity[i];
    if (!options.base_max_acceleration.empty()) vars[i].max_acceleration = options.base_max_acceleration[i];
  }
  return vars;
}

/// urdfdom accepts joints that make a link its own ancestor (a joint from a link to itself, or a
/// loop of links beside the tree); walking up from the tip or down the tree would never end.
/// Linear: each link is walked once (1 = on the current walk, 2 = reaches the root).
Status check_acyclic(const urdf::ModelInterface& urdf_model) {
  std::map<const urdf::Link*, int> state;
  for (const auto& entry : urdf_model.links_) {
    std::vector<const urdf::Link*> walk;
    for (urdf::LinkConstSharedPtr l = entry.second; l; l = l->getParent()) {
      int& s = state[l.get()];
      if (s == 2) break;
      if (s == 1) {
        return invalid_argument("urdf: malformed URDF: link " + in_quotes(l->name) +
                                " is its own ancestor (the joints form a cycle)");
      }
      s = 1;
      walk.push_back(l.get());
    }
    for (const urdf::Link* l : walk) state[l] = 2;
  }
  return Status::Ok();
}

Result<RobotModel> import(const urdf::ModelInterface& urdf_model, const UrdfImportOptions& options) {
  const urdf::LinkConstSharedPtr root = urdf_model.getRoot();
  if (!root) return invalid_argument("urdf: malformed URDF: no root link");
  if (const Status st = check_acyclic(urdf_model); !st.ok()) return st.error();

  // --- base and tip links ---
  const std::string base_name = options.base_link.empty() ? root->name : options.base_link;
  const urdf::LinkConstSharedPtr base = urdf_model.getLink(base_name);
  if (!base) {
    return invalid_field("base_link", "no link named " + in_quotes(base_name) + " in URDF robot " +
                            in_quotes(urdf_model.getName()));
  }
  std::string tip_name = options.tip_link;
  if (tip_name.empty()) {
    TipSearch search;
    search.visit(*base, 0, 0);
    // Equally long chains that differ only in fixed frames after the same last moving joint
    // (ur5e.urdf: ee_link and tool0 on wrist_3_link) are resolved by the greatest link name, so
    // that the default is deterministic; different joints (two arms, two fingers) are ambiguous.
    const auto moving_joints_above = [&](const std::string& leaf) {
      std::vector<std::string> names;
      for (urdf::LinkConstSharedPtr l = urdf_model.getLink(leaf); l && l->name != base_name; l = l->getParent()) {
        if (!l->parent_joint) break;
        if (is_moving(*l->parent_joint)) names.push_back(l->parent_joint->name);
      }
      return names;
    };
    const std::vector<std::string> first_joints = moving_joints_above(search.best.front());
    bool same_joints = true;
    for (const auto& leaf : search.best) same_joints = same_joints && moving_joints_above(leaf) == first_joints;
    if (!same_joints) {
      std::string list;
      for (const auto& nm : search.best) list += (list.empty() ? "" : ", ") + in_quotes(nm);
      return invalid_field("tip_link", "not given and ambiguous: the longest chains below base_link " +
                              in_quotes(base_name) + " end at " + list + "; name one as tip_link");
    }
    tip_name = *std::max_element(search.best.begin(), search.best.end());
  }
  const urdf::LinkConstSharedPtr tip = urdf_model.getLink(tip_name);
  if (!tip) {
    return invalid_field("tip_link", "no link named " + in_quotes(tip_name) + " in URDF robot " +
                            in_quotes(urdf_model.getName()));
  }

  // --- the chain, tip upwards to base, then reversed ---
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr link = tip; link->name != base_name;) {
    const urdf::LinkConstSharedPtr parent = link->getParent();
    if (!link->parent_joint || !parent) {
      return invalid_field("tip_link", "link " + in_quotes(tip_name) + " is not below base_link " +
                              in_quotes(base_name) + " (walking up from the tip reaches the root " +
                              in_quotes(link->name) + " without passing base_link)");
    }
    chain.push_back(link->parent_joint);
    link = parent;
  }
  std::vector<urdf::JointConstSharedPtr> ordered(chain.rbegin(), chain.rend());

  // --- variables and screws ---
  RobotModel model;
  model.name = options.name.empty() ? urdf_model.getName() : options.name;
  model.base_kind = options.base_kind;
  auto base_vars = base_variables(options);
  if (!base_vars.ok()) return std::move(base_vars).error();
  model.variables = std::move(base_vars).value();

  lie::SE3 base_T_link;  // frame of the current link at q = 0, in the base frame
  std::string joint_list;
  for (const auto& jp : ordered) {
    const urdf::Joint& j = *jp;
    const std::string where = "joint " + in_quotes(j.name) + " (" + joint_type_name(j.type) + ", " +
                              in_quotes(j.parent_link_name) + " -> " + in_quotes(j.child_link_name) + ")";
    if (j.mimic) {
      return invalid_argument("urdf: " + where + ": mimic joints are not supported (it mimics " +
                              in_quotes(j.mimic->joint_name) + "), but it lies on the chain " +
                              in_quotes(base_name) + " -> " + in_quotes(tip_name));
    }
    if (j.type == urdf::Joint::FLOATING || j.type == urdf::Joint::PLANAR ||
        j.type == urdf::Joint::UNKNOWN) {
      return invalid_argument("urdf: " + where + ": " + joint_type_name(j.type) +
                              " joints are not supported inside the chain " + in_quotes(base_name) +
                              " -> " + in_quotes(tip_name) +
                              " (model the mobile base with the base kind instead)");
    }
    const lie::SE3 origin = to_se3(j.parent_to_joint_origin_transform);
    if (!origin.matrix().allFinite()) return invalid_argument("urdf: " + where + ": <origin> is not finite");
    const lie::SE3 base_T_joint = base_T_link * origin;
    base_T_link = base_T_joint;
    if (!is_moving(j)) continue;

    const lie::Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    const double axis_norm = axis.norm();
    constexpr double kMinAxisNorm = 1e-9;  // below this the axis has no direction
    if (!std::isfinite(axis_norm) || axis_norm < kMinAxisNorm) {
      return invalid_argument("urdf: " + where + ": <axis xyz> must be a non-zero finite vector, got (" +
                              std::to_string(axis.x()) + ", " + std::to_string(axis.y()) + ", " +
                              std::to_string(axis.z()) + ")");
    }
    const lie::Vec3 w = base_T_joint.rotation() * (axis / axis_norm);
    const lie::Vec3& p = base_T_joint.translation();
    Joint joint;
    Variable var;
    var.name = j.name;
    if (j.type == urdf::Joint::PRISMATIC) {
      joint.type = JointType::kPrismatic;
      joint.screw = lie::twist(lie::Vec3::Zero(), w);
    } else {
      joint.type = JointType::kRevolute;
      joint.screw = lie::twist(w, -w.cross(p));  // [MR] Eq. (4.15)
    }
    if (j.type != urdf::Joint::CONTINUOUS) {
      if (!j.limits) return invalid_argument("urdf: " + where + ": <limit> is required");
      if (!(j.limits->lower <= j.limits->upper)) {
        return invalid_argument("urdf: " + where + ": <limit> lower must be <= upper, got lower " +
                                std::to_string(j.limits->lower) + ", upper " +
                                std::to_string(j.limits->upper));
      }
      var.position = {j.limits->lower, j.limits->upper};
    }
    if (j.limits) {
      const double v = j.limits->velocity;
      if (!(v >= 0.0)) {
        return invalid_argument("urdf: " + where + ": <limit velocity> must be >= 0, got " + std::to_string(v));
      }
      if (v > 0.0) var.velocity = {-v, v};
    }
    model.joints.push_back(joint);
    model.variables.push_back(std::move(var));
    joint_list += (joint_list.empty() ? "" : ", ") + j.name;
  }
  if (model.joints.empty()) {
    return invalid_field("tip_link", "the chain from base_link " + in_quotes(base_name) + " to tip_link " +
                            in_quotes(tip_name) + " has no revolute, continuous or prismatic joint");
  }
  model.home = base_T_link;
  model.description = "imported from URDF robot " + in_quotes(urdf_model.getName()) + ", chain " +
                      base_name + " -> " + tip_name + " (" + joint_list + ")";

  if (const Status st = validate(model); !st.ok()) {
    return Error{st.error().code, "urdf import: " + st.error().message};
  }
  return model;
}

#endif  // SLITHERS_HAVE_URDFDOM

}  // namespace

Result<RobotModel> load_urdf(std::string_view urdf, const UrdfImportOptions& options) {
  if (!looks_like_xml(urdf)) {
    if (urdf.find_first_not_of(" \t\r\n") == std::string_view::npos) {
      return invalid_argument("urdf: empty (expected URDF XML text)");
    }
    return invalid_argument("urdf: expected URDF XML text, starting with '<'");
  }
#ifdef SLITHERS_HAVE_URDFDOM
  auto parsed = parse(std::string(urdf));
  if (!parsed.ok()) return std::move(parsed).error();
  auto result = import(*parsed.value(), options);
  // urdfdom's links own their children (shared_ptr): links that form a cycle would keep each
  // other alive after the model is dropped (a leak per malformed request) unless cut here.
  for (auto& entry : parsed.value()->links_) {
    if (entry.second) entry.second->child_links.clear();
  }
  return result;
#else
  (void)options;
  return Error{Code::kFailedPrecondition, "urdf: this build of slithers has no URDF support (urdfdom not found)"};
#endif
}

Result<RobotModel> load_urdf_file(const std::string& path, const UrdfImportOptions& options) {
  auto text = io::read_file(path, io::kMaxTextFileBytes);
  if (!text.ok()) {
    Error e = std::move(text).error();
    return Error{e.code, "urdf: " + e.message};
  }
  return load_urdf(*text, options);
}

}  // namespace slithers::model
