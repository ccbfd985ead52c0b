#include "tendril/services/arg_parser.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace tendril::services {

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) {
    return std::nullopt;
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long> ParseInteger(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) {
    return std::nullopt;
  }
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return std::nullopt;
  return v;
}

namespace {

std::string Range(double min, double max) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]", min, max);
  return buf;
}

}  // namespace

ArgParser::ArgParser(std::string program, std::string usage)
    : program_(std::move(program)), usage_(std::move(usage)) {}

void ArgParser::Add(const std::string& name, Option option) {
  if (name.rfind("--", 0) != 0 || !options_.emplace(name, option).second) {
    throw std::logic_error("ArgParser: bad or repeated option " + name);
  }
}

void ArgParser::Flag(const std::string& name, bool* out) {
  Add(name, {false, [out](const std::string&) {
               *out = true;
               return std::string();
             }});
}

void ArgParser::Number(const std::string& name, double* out, double min,
                       double max) {
  Add(name, {true, [=](const std::string& v) {
               const std::optional<double> x = ParseNumber(v);
               if (!x || *x < min || *x > max) {
                 return "needs a number in " + Range(min, max);
               }
               *out = *x;
               return std::string();
             }});
}

void ArgParser::Integer(const std::string& name, long* out, long min,
                        long max) {
  Add(name, {true, [=](const std::string& v) {
               const std::optional<long> x = ParseInteger(v);
               if (!x || *x < min || *x > max) {
                 return "needs an integer from " + std::to_string(min) +
                        " to " + std::to_string(max);
               }
               *out = *x;
               return std::string();
             }});
}

void ArgParser::Text(const std::string& name, std::string* out,
                     bool allow_empty) {
  Add(name, {true, [=](const std::string& v) {
               if (v.empty() && !allow_empty) {
                 return std::string("needs a non-empty value");
               }
               *out = v;
               return std::string();
             }});
}

void ArgParser::Choice(const std::string& name, std::string* out,
                       std::vector<std::string> choices) {
  Add(name,
      {true, [=](const std::string& v) {
         if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
           std::string list;
           for (const std::string& c : choices) {
             list += (list.empty() ? "" : ", ") + c;
           }
           return "takes one of " + list;
         }
         *out = v;
         return std::string();
       }});
}

void ArgParser::Repeated(const std::string& name,
                         std::vector<std::string>* out) {
  Add(name, {true, [=](const std::string& v) {
               if (v.empty()) return std::string("needs a non-empty value");
               out->push_back(v);
               return std::string();
             }});
}

void ArgParser::Positionals(std::vector<std::string>* out) {
  positionals_ = out;
}

void ArgParser::Require(const std::string& name) { required_.push_back(name); }

bool ArgParser::Given(const std::string& name) const {
  return std::find(given_.begin(), given_.end(), name) != given_.end();
}

ArgParser::Outcome ArgParser::Parse(int argc, const char* const* argv,
                                    int first) {
  error_.clear();
  given_.clear();
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") return Outcome::kHelp;
    if (a.rfind("--", 0) != 0 || a == "--") {
      if (positionals_ == nullptr || a == "--" || a.rfind("-", 0) == 0) {
        error_ = "unexpected argument '" + a + "'";
        return Outcome::kError;
      }
      positionals_->push_back(a);
      continue;
    }
    std::optional<std::string> value;
    if (const size_t eq = a.find('='); eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    const auto it = options_.find(a);
    if (it == options_.end()) {
      error_ = "unknown option " + a;
      return Outcome::kError;
    }
    const Option& option = it->second;
    if (option.takes_value && !value) {
      if (i + 1 >= argc) {
        error_ = a + " needs a value";
        return Outcome::kError;
      }
      value = argv[++i];
    } else if (!option.takes_value && value) {
      error_ = a + " takes no value";
      return Outcome::kError;
    }
    if (const std::string why = option.set(value.value_or("")); !why.empty()) {
      error_ = a + " " + why + " (got '" + value.value_or("") + "')";
      return Outcome::kError;
    }
    given_.push_back(a);
  }
  for (const std::string& name : required_) {
    if (!Given(name)) {
      error_ = name + " is required";
      return Outcome::kError;
    }
  }
  return Outcome::kRun;
}

std::optional<int> ArgParser::ParseOrExitCode(int argc, const char* const* argv,
                                              int first) {
  switch (Parse(argc, argv, first)) {
    case Outcome::kRun:
      return std::nullopt;
    case Outcome::kHelp:
      std::fputs(usage_.c_str(), stdout);
      return 0;
    case Outcome::kError:
      break;
  }
  std::fprintf(stderr, "%s: %s (see --help)\n", program_.c_str(),
               error_.c_str());
  return 2;
}

}  // namespace tendril::services
