// sgad-keygen: writes a fresh deployment key for authenticated LCM messages.
//   sgad-keygen --out FILE [--force]

#include <iostream>

#include <CLI/CLI.hpp>

#include "common/transport/auth.h"

int main(int argc, char** argv) {
  CLI::App app(
      "sgad-keygen: writes a fresh random 32-byte deployment key (64 hex digits, mode 0600). Name it "
      "as lcm.key_file in the LCM config of every process of the deployment, copied over a channel "
      "you trust");
  std::string out;
  bool force = false;
  app.add_option("--out", out, "key file to create")->required();
  app.add_flag("--force", force, "replace an existing file");
  CLI11_PARSE(app, argc, argv);
  try {
    sgad::WriteAuthKeyFile(out, force);
    std::cout << "sgad-keygen: wrote a deployment key to " << out << " (mode 0600)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sgad-keygen: " << e.what() << "\n";
    return 2;
  }
}
