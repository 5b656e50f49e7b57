#include "tools/typo_hint.h"

#include <vector>

#include "render/core/plugin_table.h"

namespace kiln::cli {

namespace {

std::string commandPath(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a; a = a->get_parent())
    path = a->get_name() + (path.empty() ? "" : " " + path);
  return path;
}

std::string unknownOption(const CLI::App* app, const std::string& name) {
  std::vector<std::string> known = {"--help"};
  for (const CLI::Option* opt : app->get_options()) {
    for (const std::string& l : opt->get_lnames()) known.push_back("--" + l);
    for (const std::string& s : opt->get_snames()) known.push_back("-" + s);
  }
  std::string message = "`" + commandPath(app) + "` has no option " + name;
  const std::string nearest = nearestName(name, known);
  if (!nearest.empty()) message += "; did you mean " + nearest + "?";
  return message + " (see `" + commandPath(app) + " --help`)";
}

}  // namespace

std::string typoHint(CLI::App& app, int argc, const char* const* argv) {
  CLI::App* current = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") return "";
    if (word.size() > 1 && word[0] == '-') {
      const std::string name = word.substr(0, word.find('='));
      if (name == "-h" || name == "--help" || name == "--version") continue;
      const CLI::Option* opt = current->get_option_no_throw(name);
      // Before any command, CLI11's own message (a command is required) says it best.
      if (!opt) return current == &app ? "" : unknownOption(current, name);
      // Its value is the next word unless given after '='.
      if (opt->get_items_expected_min() > 0 && name.size() == word.size()) ++i;
      continue;
    }
    const std::vector<CLI::App*> subs = current->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) continue;  // a positional argument
    CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (CLI::App* s : subs) {
      names.push_back(s->get_name());
      if (s->get_name() == word) next = s;
    }
    if (!next) {
      std::string message = "`" + commandPath(current) + "` has no command \"" + word + "\"";
      const std::string nearest = nearestName(word, names);
      if (!nearest.empty())
        message += "; did you mean `" + commandPath(current) + " " + nearest + "`?";
      return message + " It has " + joinNames(names) + ".";
    }
    current = next;
  }
  return "";
}

}  // namespace kiln::cli
