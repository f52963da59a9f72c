// The incline program: incline::run (program.hpp) on the command line.
#include "program.hpp"

int main(int argc, char** argv) { return incline::run(std::vector<std::string>(argv + 1, argv + argc)); }
