// coevo-info: prints the version of coevo and the backends compiled into it.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "coevo/coevo.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Prints the coevo version and the backends compiled into this build."};
  bool json = false;
  app.add_flag("--json", json, "print one JSON object instead of text");
  app.footer(coevo::cli::exit_code_footer(coevo::cli::info_exit_codes));
  try {
    coevo::cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return coevo::cli::report("coevo-info", coevo::cli::info_exit_codes, "bad_input",
                              std::string(e.what()) + " (see --help)", coevo::cli::has_flag(argc, argv, "--json"));
  }
  if (json) {
    nlohmann::json j{{"version", coevo::library_version()},
                     {"cholmod", coevo::config::has_cholmod},
                     {"ipopt", coevo::config::has_ipopt}};
    j["status"] = "ok";
    std::cout << coevo::cli::dump(j) << "\n";
  } else {
    std::cout << coevo::build_info();
  }
  return 0;
}
