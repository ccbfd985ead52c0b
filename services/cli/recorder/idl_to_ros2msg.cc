// Build-time tool: turns the project's IDL files (the subset idl/ uses:
// modules, structs, enums, primitive members, sequence<T[, N]>, fixed
// arrays and scoped type names) into ros2msg schemas, and writes a C++
// source with one table entry per struct: its DDS type name (as fastddsgen
// -typeros2 registers it), its ROS 2 name pkg/msg/Type, and its ros2msg
// text (the .msg body, then every dependency after a line of 80 '=' and
// "MSG: pkg/msg/Type"). IDL enums are 4-byte in CDR: they become uint32
// with one constant per enumerator.
//
//   idl_to_ros2msg OUT.cc IDL_ROOT FILE.idl...
//
// `#include "x.idl"` lines are followed (relative to IDL_ROOT), so files
// may come in any order.
//
// Exits 1 naming the file and token it cannot parse.

#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Member {
  std::string type;  // IDL type: primitive or scoped name (resolved)
  bool sequence = false;
  long bound = 0;  // sequence bound, 0 for none
  long array = 0;  // fixed array length, 0 for none
  std::string name;
};

struct Struct {
  std::string scoped;  // a::b::C
  std::vector<Member> members;
};

std::map<std::string, Struct> structs;                  // by scoped name
std::map<std::string, std::vector<std::string>> enums;  // by scoped name
std::vector<std::string> order;                         // structs, in order

std::vector<std::string> Tokenize(const std::string& text) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const std::size_t end = text.find("*/", i + 2);
      i = end == std::string::npos ? text.size() : end + 2;
    } else if (c == '#') {  // preprocessor line
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == ':' && i + 1 < text.size() && text[i + 1] == ':') {
      out.push_back("::");
      i += 2;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[j])) ||
              text[j] == '_')) {
        ++j;
      }
      out.push_back(text.substr(i, j - i));
      i = j;
    } else {
      out.push_back(std::string(1, c));
      ++i;
    }
  }
  return out;
}

const std::map<std::string, std::string>& Primitives() {
  static const std::map<std::string, std::string> m = {
      {"double", "float64"},
      {"float", "float32"},
      {"boolean", "bool"},
      {"octet", "byte"},
      {"char", "char"},
      {"string", "string"},
      {"int8", "int8"},
      {"uint8", "uint8"},
      {"int16", "int16"},
      {"uint16", "uint16"},
      {"int32", "int32"},
      {"uint32", "uint32"},
      {"int64", "int64"},
      {"uint64", "uint64"},
      {"short", "int16"},
      {"long", "int32"},
      {"long long", "int64"},
      {"unsigned short", "uint16"},
      {"unsigned long", "uint32"},
      {"unsigned long long", "uint64"}};
  return m;
}

class Parser {
 public:
  Parser(std::vector<std::string> tokens, std::string file)
      : t_(std::move(tokens)), file_(std::move(file)) {}

  void File() {
    while (pos_ < t_.size()) Definition();
  }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    throw std::runtime_error(file_ + ": " + what + " at token '" +
                             (pos_ < t_.size() ? t_[pos_] : "<end>") + "'");
  }
  const std::string& Peek() {
    static const std::string end;
    return pos_ < t_.size() ? t_[pos_] : end;
  }
  std::string Next() {
    if (pos_ >= t_.size()) Fail("unexpected end");
    return t_[pos_++];
  }
  void Expect(const std::string& s) {
    if (Next() != s) {
      --pos_;
      Fail("expected '" + s + "'");
    }
  }
  std::string Scope() const {
    std::string s;
    for (const auto& m : scope_) s += m + "::";
    return s;
  }
  void Definition() {
    const std::string kw = Next();
    if (kw == "module") {
      scope_.push_back(Next());
      Expect("{");
      while (Peek() != "}") Definition();
      Expect("}");
      Expect(";");
      scope_.pop_back();
    } else if (kw == "struct") {
      Struct s;
      s.scoped = Scope() + Next();
      Expect("{");
      while (Peek() != "}") s.members.push_back(ParseMember());
      Expect("}");
      Expect(";");
      if (structs.count(s.scoped) == 0) order.push_back(s.scoped);
      structs[s.scoped] = s;
    } else if (kw == "enum") {
      const std::string name = Scope() + Next();
      Expect("{");
      std::vector<std::string> values;
      while (Peek() != "}") {
        values.push_back(Next());
        if (Peek() == ",") Next();
      }
      Expect("}");
      Expect(";");
      enums[name] = values;
    } else if (kw == ";") {
    } else {
      --pos_;
      Fail("unsupported definition");
    }
  }
  // A type name: primitive (possibly two or three words) or scoped.
  std::string TypeName() {
    std::string first = Next();
    if (first == "unsigned") {
      std::string t = "unsigned " + Next();
      if (Peek() == "long" && t == "unsigned long") t += " " + Next();
      return t;
    }
    if (first == "long" && Peek() == "long") return first + " " + Next();
    if (first == "::") first = Next();
    std::string name = first;
    while (Peek() == "::") {
      Next();
      name += "::" + Next();
    }
    return Resolve(name);
  }
  std::string Resolve(const std::string& name) {
    if (Primitives().count(name) != 0) return name;
    // Innermost scope first, as IDL does.
    for (std::size_t n = scope_.size() + 1; n-- > 0;) {
      std::string s;
      for (std::size_t i = 0; i < n; ++i) s += scope_[i] + "::";
      if (structs.count(s + name) != 0 || enums.count(s + name) != 0)
        return s + name;
    }
    Fail("unknown type " + name);
  }
  Member ParseMember() {
    Member m;
    if (Peek() == "sequence") {
      Next();
      Expect("<");
      m.sequence = true;
      m.type = TypeName();
      if (Peek() == ",") {
        Next();
        m.bound = std::stol(Next());
      }
      Expect(">");
    } else {
      m.type = TypeName();
    }
    m.name = Next();
    if (Peek() == "[") {
      Next();
      m.array = std::stol(Next());
      Expect("]");
    }
    Expect(";");
    return m;
  }

  std::vector<std::string> t_;
  std::string file_;
  std::size_t pos_ = 0;
  std::vector<std::string> scope_;
};

// a::msg::B -> a/msg/B (schema name); in field types a/B as .msg files do.
std::string RosName(const std::string& scoped) {
  std::string out = scoped;
  for (std::size_t p; (p = out.find("::")) != std::string::npos;)
    out.replace(p, 2, "/");
  return out;
}
std::string FieldTypeName(const std::string& scoped) {
  std::string n = RosName(scoped);
  const std::size_t p = n.find("/msg/");
  if (p != std::string::npos) n.replace(p, 5, "/");
  return n;
}

std::string MsgBody(const Struct& s, std::vector<std::string>* deps) {
  std::ostringstream out;
  std::set<std::string> constants_done;
  for (const Member& m : s.members) {
    std::string type;
    auto prim = Primitives().find(m.type);
    if (prim != Primitives().end()) {
      type = prim->second;
    } else if (enums.count(m.type) != 0) {
      type = "uint32";
      if (constants_done.insert(m.type).second) {
        const auto& values = enums.at(m.type);
        for (std::size_t i = 0; i < values.size(); ++i) {
          out << "uint32 " << values[i] << "=" << i << "\n";
        }
      }
    } else {
      type = FieldTypeName(m.type);
      deps->push_back(m.type);
    }
    if (m.sequence)
      type += m.bound > 0 ? "[<=" + std::to_string(m.bound) + "]" : "[]";
    if (m.array > 0) type += "[" + std::to_string(m.array) + "]";
    out << type << " " << m.name << "\n";
  }
  return out.str();
}

std::string Schema(const std::string& top) {
  std::vector<std::string> queue;
  std::string text = MsgBody(structs.at(top), &queue);
  std::set<std::string> done = {top};
  for (std::size_t i = 0; i < queue.size(); ++i) {
    if (!done.insert(queue[i]).second) continue;
    text += std::string(80, '=') + "\nMSG: " + FieldTypeName(queue[i]) + "\n";
    text += MsgBody(structs.at(queue[i]), &queue);
  }
  return text;
}

std::string CString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {
      out += "\\n\"\n    \"";
    } else if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// fastddsgen -typeros2: a::msg::B is registered as a::msg::dds_::B_.
std::string DdsTypeName(const std::string& scoped) {
  const std::size_t p = scoped.rfind("::");
  return scoped.substr(0, p) + "::dds_::" + scoped.substr(p + 2) + "_";
}

std::set<std::string> parsed_files;

void ParseFile(const std::string& root, const std::string& path) {
  if (!parsed_files.insert(path).second) return;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::string text{std::istreambuf_iterator<char>(in),
                         std::istreambuf_iterator<char>()};
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t inc = line.find("#include \"");
    if (inc == std::string::npos) continue;
    const std::size_t begin = inc + 10;
    const std::size_t end = line.find('"', begin);
    if (end != std::string::npos)
      ParseFile(root, root + "/" + line.substr(begin, end - begin));
  }
  Parser(Tokenize(text), path).File();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: idl_to_ros2msg OUT.cc IDL_ROOT FILE.idl...\n");
    return 2;
  }
  try {
    for (int i = 3; i < argc; ++i) ParseFile(argv[2], argv[i]);
    std::ostringstream out;
    out << "// Generated by idl_to_ros2msg from idl/*.idl; do not edit.\n"
        << "#include \"ros2msg_schemas.h\"\n\n"
        << "namespace tendril::cli {\n\n"
        << "const std::vector<Ros2MsgSchema>& Ros2MsgSchemas() {\n"
        << "  static const std::vector<Ros2MsgSchema> schemas = {\n";
    for (const std::string& s : order) {
      out << "  {" << CString(DdsTypeName(s)) << ",\n    "
          << CString(RosName(s)) << ",\n    " << CString(Schema(s)) << "},\n";
    }
    out << "  };\n  return schemas;\n}\n\n}  // namespace tendril::cli\n";
    std::ofstream file(argv[1]);
    file << out.str();
    if (!file) throw std::runtime_error(std::string("cannot write ") + argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "idl_to_ros2msg: %s\n", e.what());
    return 1;
  }
  return 0;
}
