#pragma once
// The command line and run files of the programs, read by CLI11 (Debian's libcli11-dev). A
// program lists its options once, as a table of Flag entries; from that table come the parser
// (--flag VALUE and --flag=VALUE, --config FILE, command-line flags overriding the file), the
// --help text and the run file (config.toml) holding every option's effective value. Errors are
// ParameterErrors naming the flag (and the run file, for a value read from it), the value and
// what is allowed.
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "rheodem/core/error.hpp"

namespace cli {

inline double parse_double(const std::string& flag, const std::string& s) {
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "a number");
  return v;
}
inline long long parse_int(const std::string& flag, const std::string& s) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "an integer");
  return v;
}
inline bool parse_switch(const std::string& flag, const std::string& s) {
  if (s == "true" || s == "1") return true;
  if (s == "false" || s == "0" || s == "-1") return false;  // (-1: CLI11's "false" of a switch)
  throw rheodem::ParameterError(flag, "'" + s + "'", "true or false");
}

// One option of a program O: its flag, its place in --help, and how its value is read into the
// options and written back out of them.
template <class O>
struct Flag {
  std::string name;   // "--theta"; without the dashes ("dumps"): the positional arguments
  std::string group;  // its heading in --help
  std::string value;  // the value's name in --help ("DEG"); empty: a switch
  std::string help;   // meaning, unit, range and default
  std::function<void(O&, const std::string&)> set;      // a switch gets "true" or "false"
  std::function<std::vector<std::string>(const O&)> get;  // its effective value(s); none: not set
  bool is_text = false;  // a string: quoted in a run file
  bool is_switch() const { return value.empty(); }
  bool positional() const { return name.rfind("--", 0) != 0; }
  std::string key() const { return positional() ? name : name.substr(2); }  // its name in a run file
};

// The text of a value for a run file and for messages.
inline std::vector<std::string> text_of(double v) { return {rheodem::detail::format_real(v)}; }
template <class I>
  requires std::is_integral_v<I>
std::vector<std::string> text_of(I v) {
  if constexpr (std::is_same_v<I, bool>) return {v ? "true" : "false"};
  else return {std::to_string(v)};
}
inline std::vector<std::string> text_of(const std::string& s) { return s.empty() ? std::vector<std::string>{} : std::vector{s}; }
template <class T>
std::vector<std::string> text_of(const std::optional<T>& v) {
  return v ? text_of(*v) : std::vector<std::string>{};
}

// Table entries of the common kinds; field(o) is the option's place in O.
template <class O, class F>
Flag<O> real(std::string name, std::string group, std::string value, std::string help, F field) {
  return {name, group, value, help, [=](O& o, const std::string& v) { field(o) = parse_double(name, v); },
          [=](const O& o) { return text_of(field(o)); }};
}
// An integer in [lo, hi]; allowed is what a refusal says is allowed.
template <class O, class F>
Flag<O> integer(std::string name, std::string group, std::string value, std::string help, F field, long long lo,
                long long hi, std::string allowed) {
  return {name, group, value, help,
          [=](O& o, const std::string& v) {
            const long long n = parse_int(name, v);
            if (n < lo || n > hi) throw rheodem::ParameterError(name, std::to_string(n), allowed);
            field(o) = static_cast<std::remove_cvref_t<decltype(*&field(o))>>(n);
          },
          [=](const O& o) { return text_of(field(o)); }};
}
// A string; check(v) refuses a bad one.
template <class O, class F, class C>
Flag<O> text(std::string name, std::string group, std::string value, std::string help, F field, C check) {
  return {name, group, value, help,
          [=](O& o, const std::string& v) {
            check(v);
            field(o) = v;
          },
          [=](const O& o) { return text_of(field(o)); }, true};
}
// A switch; inverted: the flag sets the field to false (--no-plots).
template <class O, class F>
Flag<O> toggle(std::string name, std::string group, std::string help, F field, bool inverted = false) {
  return {name, group, "", help, [=](O& o, const std::string& v) { field(o) = parse_switch(name, v) != inverted; },
          [=](const O& o) { return text_of(static_cast<bool>(field(o) != inverted)); }};
}

// What a command line and its run file gave.
struct Parsed {
  std::set<std::string> given;     // the flags given, on the command line or in the run file
  std::vector<std::string> args;   // the same as one command line (no --config), in table order
  std::string run_file;            // --config FILE ("" without)
  std::set<std::string> from_file;  // the flags whose value came from the run file
  bool help = false, version = false;
};

// The CLI11 application of a table: its options, grouped as --help lists them.
template <class O>
struct Application {
  CLI::App app;
  std::map<std::string, CLI::Option*> option;  // by flag name
  std::vector<std::string> positional;         // the positional arguments (a table entry without dashes)
  CLI::Option* config = nullptr;
  CLI::Option* help = nullptr;
  CLI::Option* version = nullptr;

  Application(const std::string& program, const std::string& description, const std::string& footer,
              const std::vector<Flag<O>>& flags) : app(description, program) {
    app.set_help_flag();  // (--help is an ordinary flag: the values are checked before it is answered)
    app.allow_config_extras(CLI::config_extras_mode::error);
    app.get_formatter()->column_width(30);
    app.footer(footer);
    for (const auto& f : flags) {
      CLI::Option* op = nullptr;
      if (f.positional()) op = app.add_option(f.name, positional, f.help)->type_name(f.value);
      else if (f.is_switch()) op = app.add_flag(f.name)->description(f.help);
      else op = app.add_option(f.name, f.help)->type_name(f.value);
      if (!f.positional()) op->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);  // (twice: refused below)
      op->group(f.group);
      option[f.name] = op;
    }
    const std::string general = "run files and help";
    config = app.set_config("--config", "", "read options from FILE (TOML lines name = value, the flag's name without dashes);\n"
                                            "flags on the command line override it")
                 ->type_name("FILE")
                 ->group(general);
    help = app.add_flag("-h,--help")->description("this text (after the values given are checked)")->group(general)->configurable(false);
    version = app.add_flag("--version")->description("the program's version")->group(general)->configurable(false);
  }
};

// Reads args (and the run file of --config) into o through the table; the checks of values
// together are the program's, after this.
template <class O>
Parsed parse(O& o, const std::vector<Flag<O>>& flags, std::vector<std::string> args, const std::string& program) {
  using rheodem::ParameterError;
  // "--flag VALUE" becomes "--flag=VALUE": the value may be anything, even start with '-'
  std::set<std::string> takes_value = {"--config"};
  for (const auto& f : flags)
    if (!f.is_switch() && !f.positional()) takes_value.insert(f.name);
  std::vector<std::string> joined;
  Parsed p;
  std::set<std::string> on_command_line;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    const std::string name = a.substr(0, a.find('='));
    if (a.rfind("--", 0) == 0) on_command_line.insert(name);
    if (takes_value.count(a)) {
      if (k + 1 >= args.size()) throw ParameterError(a, "(missing)", "a value after " + a);
      joined.push_back(a + "=" + args[++k]);
    } else {
      joined.push_back(a);
    }
    // (CLI11 reads "--flag=" as a flag without its value: an empty value is refused here, as
    // the flag itself refuses it)
    if (joined.back().rfind("--", 0) == 0 && joined.back().find('=') + 1 == joined.back().size()) {
      for (const auto& f : flags)
        if (f.name == name) f.set(o, "");
      throw ParameterError(name, "''", "a value");
    }
    if (name == "--config") p.run_file = joined.back().substr(std::min(joined.back().size(), name.size() + 1));
  }
  if (!p.run_file.empty()) {  // (CLI11 would read a FIFO or /dev/zero without end)
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p.run_file, ec) || std::filesystem::file_size(p.run_file, ec) > (1u << 20) || ec)
      throw ParameterError("--config", "'" + p.run_file + "'", "a regular file of at most 1 MiB (TOML lines: name = value)");
  }
  Application<O> cli(program, "", "", flags);
  std::vector<std::string> reversed(joined.rbegin(), joined.rend());  // (CLI11 takes them from the back)
  try {
    cli.app.parse(reversed);
  } catch (const CLI::ExtrasError&) {
    const auto rest = cli.app.remaining();
    std::string first = rest.empty() ? "?" : rest.front();
    for (const auto& r : rest)
      if (r.rfind("-", 0) == 0) {
        first = r;
        break;
      }
    throw ParameterError("option", "'" + first + "'", "one of the flags listed by --help");
  } catch (const CLI::FileError&) {
    throw ParameterError("--config", "'" + p.run_file + "'", "a readable run file (TOML lines: name = value)");
  } catch (const CLI::ConfigError& e) {
    // (CLI11 says "INI was not able to parse KEY" for a key that is no option)
    const std::string what = e.what(), marker = "not able to parse ";
    const auto at = what.find(marker);
    const std::string key = at == std::string::npos ? what : "key '" + what.substr(at + marker.size()) + "'";
    throw ParameterError("--config " + p.run_file, key, "the options listed by --help, named without dashes (theta = 24, quiet = true)");
  } catch (const CLI::ParseError& e) {
    throw ParameterError("arguments", e.what(), "the flags and values listed by --help");
  }
  p.help = cli.help->count() > 0;
  p.version = cli.version->count() > 0;
  const auto values = [&](const Flag<O>& f) {
    return f.positional() ? cli.positional : cli.option.at(f.name)->results();
  };
  for (const auto& f : flags) {
    const std::vector<std::string> v = values(f);
    if (v.empty()) continue;
    const bool from_file = !f.positional() && !on_command_line.count(f.name);
    const std::string where = from_file ? f.name + " (in " + p.run_file + ")" : f.name;
    if (!f.positional() && v.size() > 1) throw ParameterError(where, "given twice", "each flag at most once");
    try {
      for (const auto& x : v) f.set(o, x);
    } catch (const ParameterError& e) {
      throw from_file ? e.renamed(where) : e;
    }
    p.given.insert(f.name);
    if (from_file) p.from_file.insert(f.name);
    if (f.positional()) {
      p.args.insert(p.args.end(), v.begin(), v.end());
    } else if (f.is_switch()) {
      if (f.get(o) == std::vector<std::string>{"true"}) p.args.push_back(f.name);  // (off by default)
    } else {
      p.args.push_back(f.name);
      p.args.push_back(v.front());
    }
  }
  return p;
}

// The program's checks of the values together, with a value read from the run file named as such.
template <class F>
void naming_the_run_file(const Parsed& p, F&& check) {
  try {
    check();
  } catch (const rheodem::ParameterError& e) {
    if (!p.from_file.count(e.parameter())) throw;
    throw e.renamed(e.parameter() + " (in " + p.run_file + ")");
  }
}

// --help: the table's options by group, then the footer (outputs, exit codes).
template <class O>
std::string help_text(const std::string& program, const std::string& description, const std::string& footer,
                      const std::vector<Flag<O>>& flags) {
  return Application<O>(program, description, footer, flags).app.help();
}

// Runs validate(); an error naming a library parameter found in flags (parameter -> flag) is
// rethrown naming the program's flag instead, so the user reads the flag they gave.
template <class F>
void renaming_parameters(const std::map<std::string, std::string>& flag, F&& validate) {
  try {
    validate();
  } catch (const rheodem::ParameterError& e) {
    const auto it = flag.find(e.parameter());
    if (it == flag.end()) throw;
    throw e.renamed(it->second);
  }
}

// Whether CLI11's reader gives back values from line (it reads no escapes, and takes '#' as a
// comment anywhere in a line).
inline bool reads_back(const std::string& line, const std::vector<std::string>& values) {
  std::istringstream in(line + "\n");
  const auto items = CLI::ConfigTOML().from_config(in);
  return items.size() == 1 && items[0].inputs == values;
}

// The run file of o: every option of the table with its value (a comment for one not set), so
// that `PROGRAM --config FILE` runs the same again. A value no quoting reads back as it is is
// left out with a comment saying so (give it on the command line).
template <class O>
std::string run_file(const O& o, const std::vector<Flag<O>>& flags, const std::string& header) {
  std::ostringstream s;
  s << header;
  std::string group;
  for (const auto& f : flags) {
    if (f.group != group) s << "\n# " << (group = f.group) << "\n";
    const std::vector<std::string> v = f.get(o);
    if (v.empty()) {
      s << "# " << f.key() << " =   (not set)\n";
      continue;
    }
    // what one invocation asked for, not what the run is: a rerun from the file must not
    // overwrite this run's results or stop where this one was told to
    if (f.key() == "overwrite" || f.key() == "stop-at-step" || f.key() == "restart") {
      s << "# " << f.key() << " =   (this invocation's; give it on the command line)\n";
      continue;
    }
    std::string line = "# " + f.key() + ": not representable in a run file; give it on the command line";
    for (const char quote : {'\'', '"'}) {
      std::string candidate = f.key() + " = " + (f.positional() ? "[" : "");
      for (std::size_t k = 0; k < v.size(); ++k)
        candidate += (k ? ", " : "") + (f.is_text ? quote + v[k] + quote : v[k]);
      candidate += f.positional() ? "]" : "";
      if (reads_back(candidate, v)) {
        line = candidate;
        break;
      }
    }
    s << line << "\n";
  }
  return s.str();
}

}  // namespace cli
