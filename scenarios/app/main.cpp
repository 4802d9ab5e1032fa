// agedem command-line entry point. Subcommands are wired in as their modules land.
#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
    CLI::App app{"agedem: accelerated-time bonded-particle DEM for static fatigue"};
    app.require_subcommand(0, 1);
    CLI11_PARSE(app, argc, argv);
    std::cout << app.help();
    return 0;
}
