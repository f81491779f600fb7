// mpapic case: validates a case file (with overrides) and prints it as resolved.
#include <cstdlib>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "data_formats/case_file.hpp"

namespace mpapic::apps {

void add_case_command(CLI::App& app) {
  struct Options {
    std::string file;
    std::vector<std::string> overrides;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("case", "Validate a case file and print it with overrides applied");
  cmd->add_option("CASE", opt->file, "case file (TOML)")->required();
  cmd->add_option("--set", opt->overrides, "override a key: --set micropolar.nu_t=0.02");
  returns_code(cmd, [opt] {
    Case c = load_case(opt->file, opt->overrides);
    print_case_notes(c);
    std::cout << "# " << c.name << " (" << c.domain.dim << "D, " << c.domain.cells[0];
    for (int a = 1; a < c.domain.dim; ++a) std::cout << " x " << c.domain.cells[a];
    std::cout << " cells, h = " << c.domain.h() << ")\n" << c.resolved_toml << "\n";
    return 0;
  });
}

}  // namespace mpapic::apps
