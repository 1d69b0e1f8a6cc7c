/// \brief Entry point of the `talus` executable.
#include <iostream>
#include <string>
#include <vector>

#include "app/application.h"

int main(int argc, char** argv) {
  std::vector<std::string> arguments(argv + 1, argv + argc);
  return talus::run_application(arguments, std::cin);
}
