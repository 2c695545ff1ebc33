// nmc settings list|show|docs: every settings table (core/settings.h), the
// source of each command's --set keys and of the docs' settings tables.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/nmc/commands.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/eval/settings_tables.h"
#include "nmc/train/settings_tables.h"

namespace nmc::app {

namespace {

// Every table of the library: train's and below, then eval's.
const std::vector<SettingsTable>& AllTables() {
  static const std::vector<SettingsTable> all = [] {
    std::vector<SettingsTable> t = train::AllSettingsTables();
    for (const SettingsTable& e : eval::EvalSettingsTables()) t.push_back(e);
    return t;
  }();
  return all;
}

}  // namespace

void RegisterSettingsCommands(CLI::App* app) {
  CLI::App* grp = app->add_subcommand("settings", "every setting: name, default, range, meaning");
  grp->require_subcommand(1);
  {
    auto* cmd = grp->add_subcommand("list", "the settings tables and where each is set");
    cmd->callback([] {
      for (const SettingsTable& t : AllTables())
        std::printf("%-18s %3zu fields  %s\n", t.name.c_str(), t.fields.size(), t.where.c_str());
    });
  }
  {
    auto* cmd = grp->add_subcommand("show", "one table: nmc settings show RlConfig [--markdown]");
    auto name = std::make_shared<std::string>();
    auto markdown = std::make_shared<bool>(false);
    cmd->add_option("name", *name, "table name (nmc settings list)")->required();
    cmd->add_flag("--markdown", *markdown, "as a Markdown table");
    cmd->callback([=] {
      const SettingsTable& t = FindSettingsTable(AllTables(), *name, "name");
      std::printf("%s (set with %s)\n%s", t.name.c_str(), t.where.c_str(),
                  (*markdown ? FieldsMarkdown(t.fields) : FieldsText(t.fields)).c_str());
    });
  }
  {
    auto* cmd = grp->add_subcommand(
        "docs", "fill the <!-- settings:NAME --> tables of the Markdown files in a folder");
    auto dir = std::make_shared<std::string>("docs");
    auto check = std::make_shared<bool>(false);
    cmd->add_option("--dir", *dir, "folder of .md files")->capture_default_str();
    cmd->add_flag("--check", *check, "change nothing; exit 1 naming each file that is out of date");
    cmd->callback([=] {
      if (!std::filesystem::is_directory(*dir)) ThrowInputError("--dir", *dir, "not a directory");
      int stale = 0;
      for (const auto& e : std::filesystem::directory_iterator(*dir)) {
        if (e.path().extension() != ".md") continue;
        const std::string path = e.path().string();
        const std::string text = ReadFile(path);
        const std::string filled = FillSettingsMarkers(AllTables(), text, path);
        if (filled == text) continue;
        ++stale;
        if (*check) {
          std::printf("%s: settings tables out of date (nmc settings docs --dir %s)\n",
                      path.c_str(), dir->c_str());
        } else {
          WriteFileAtomic(path, filled);
          std::printf("wrote %s\n", path.c_str());
        }
      }
      if (*check && stale > 0) throw InputError(std::to_string(stale) + " file(s) out of date");
    });
  }
}

}  // namespace nmc::app
