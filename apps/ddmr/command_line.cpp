#include "command_line.hpp"

#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/base/text.hpp"

namespace ddmr::cli {

namespace {

const SourcePos kCommandLine{"command line"};

/// The names of the app's subcommands, in declaration order.
std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

/// The long options of a command, "--name", plus --help and --version.
std::vector<std::string> option_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : cmd.get_options()) {
    for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
  }
  return names;
}

const CLI::Option* find_option(const CLI::App& cmd, std::string_view dashed) {
  for (const CLI::Option* opt : cmd.get_options()) {
    for (const std::string& l : opt->get_lnames())
      if (dashed == "--" + l) return opt;
  }
  return nullptr;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string guess = text::closest(word, candidates);
  return guess.empty() ? std::string() : "did you mean " + guess + "?";
}

[[noreturn]] void unknown_option(const CLI::App& cmd, std::string_view name,
                                 const std::string& where) {
  const std::vector<std::string> names = option_names(cmd);
  throw InputError(kCommandLine, text::printable(name), "unknown option for " + where,
                   "one of " + text::join(names, ", "), {}, did_you_mean(name, names));
}

/// A --set value must be KEY=VALUE. `next` is the argument after it, if any: when the user wrote
/// `--set KEY VALUE`, CLI11 would take VALUE as the scenario file.
void check_set_value(std::string_view value, std::size_t number, const char* next) {
  if (value.find('=') != std::string_view::npos) return;
  std::string hint;
  if (next != nullptr && next[0] != '-' && value.find(' ') == std::string_view::npos)
    hint = "write --set " + text::printable(value) + "=" + text::printable(next) +
           " (with '=' and no spaces)";
  throw InputError(SourcePos{"--set #" + std::to_string(number)}, "", "must be KEY=VALUE",
                   "KEY=VALUE such as motor.inductance=0.00066", text::in_quotes(value), hint);
}

/// Checks the options of one command from argv[first] on.
void check_command_options(const CLI::App& cmd, int first, int argc, const char* const* argv) {
  const std::string where = "ddmr " + cmd.get_name();
  std::size_t sets = 0;
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") return;  // the rest are positional
    if (arg.size() < 2 || arg[0] != '-') continue;
    if (arg == "-h") continue;
    if (arg[1] != '-') unknown_option(cmd, arg, where);
    const std::size_t eq = arg.find('=');
    const std::string_view name = arg.substr(0, eq);
    const CLI::Option* opt = find_option(cmd, name);
    if (opt == nullptr) unknown_option(cmd, name, where);
    if (opt->get_type_size() == 0) continue;  // a flag
    // an option with a value: `--name=value` or `--name value`
    std::string_view value;
    const char* next = nullptr;
    if (eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      next = i + 1 < argc ? argv[i + 1] : nullptr;
    } else if (i + 1 < argc) {
      value = argv[++i];
      next = i + 1 < argc ? argv[i + 1] : nullptr;
    } else {
      continue;  // CLI11 reports the missing value
    }
    if (name == "--set") check_set_value(value, ++sets, next);
  }
}

}  // namespace

void check_command_line(const CLI::App& app, int argc, const char* const* argv) {
  const std::vector<std::string> commands = command_names(app);
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h" || arg == "--version") return;  // CLI11 answers these
    if (!arg.empty() && arg[0] == '-') {
      throw InputError(kCommandLine, text::printable(arg), "unknown option before the command",
                       "a command first: one of " + text::join(commands, ", "), {},
                       did_you_mean(arg, {"--help", "--version"}));
    }
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == arg) return check_command_options(*sub, i + 1, argc, argv);
    }
    throw InputError(kCommandLine, text::printable(arg), "unknown command",
                     "one of " + text::join(commands, ", "), {}, did_you_mean(arg, commands));
  }
}

InputError command_line_error(const CLI::App& app, const CLI::ParseError& e) {
  const std::vector<std::string> commands = command_names(app);
  std::string context = "ddmr";
  for (const CLI::App* sub : app.get_subcommands()) context += " " + sub->get_name();
  const std::string hint = context + " --help lists the arguments";
  const std::string what = e.what();
  const std::string name = e.get_name();
  if (name == "RequiredError" && app.get_subcommands().empty()) {
    return InputError(kCommandLine, "", "a command is required", "one of " + text::join(commands, ", "),
                      {}, "ddmr --help lists them");
  }
  // CLI11 2.1's messages: "NAME is required", "--opt: 1 required TYPE missing",
  // "Could not convert: --opt = VALUE", "The following argument was not expected: X"
  if (const auto p = what.find(" is required"); name == "RequiredError" && p != std::string::npos) {
    return InputError(kCommandLine, what.substr(0, p), "missing argument", {}, {}, hint);
  }
  if (const auto p = what.find(": "); name == "ArgumentMismatch" && p != std::string::npos) {
    return InputError(kCommandLine, what.substr(0, p), "needs a value", {}, {}, hint);
  }
  if (const auto p = what.find(" = "); name == "ConversionError" && p != std::string::npos) {
    const std::string::size_type start = what.find(": ");
    const std::string opt = start == std::string::npos ? std::string() : what.substr(start + 2, p - start - 2);
    return InputError(kCommandLine, text::printable(opt), "not a valid value",
                      opt == "--threads" ? "a whole number >= 0" : std::string(),
                      text::in_quotes(what.substr(p + 3)), hint);
  }
  if (const auto p = what.find(": ");
      p != std::string::npos && what.rfind("The following argument", 0) == 0) {
    return InputError(kCommandLine, "", "unexpected argument", {},
                      text::in_quotes(what.substr(p + 2)), hint);
  }
  std::string problem = what;
  if (!problem.empty())
    problem[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(problem[0])));
  return InputError(kCommandLine, "", text::printable(problem), {}, {}, hint);
}

}  // namespace ddmr::cli
