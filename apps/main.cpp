#include <filesystem>
#include <iostream>
#include <system_error>

#include "cli.hpp"
#include "voidwave/pipeline/steps.hpp"

int main(int argc, char** argv) {
  // The pipeline's side-by-side steps run this same executable.
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) voidwave::pipeline::set_voidwave_executable(self.string());
  return voidwave::run_cli(std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
}
