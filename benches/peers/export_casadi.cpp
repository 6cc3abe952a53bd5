// Saves casadi-kin-dyn's symbolic (SX) functions of one URDF, CasADi's Pinocchio:
// `export_casadi ROBOT.urdf OUT_DIR` writes OUT_DIR/{rnea,crba,aba}.casadi and prints nv.
// Built by casadi.sh against the casadi-kin-dyn wheel (pin 2.6 and its CasADi library); its
// Python module is not used, as it clashes with the casadi module's own build of the library.
#include <casadi/casadi.hpp>
#include <casadi_kin_dyn/casadi_kin_dyn.h>

#include <fstream>
#include <iostream>
#include <sstream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: export_casadi ROBOT.urdf OUT_DIR\n";
    return 2;
  }
  std::ifstream file(argv[1]);
  std::stringstream urdf;
  urdf << file.rdbuf();
  casadi_kin_dyn::CasadiKinDyn kd(urdf.str());
  if (kd.nq() != kd.nv()) {
    std::cerr << argv[1] << ": not a fixed-base arm (nq " << kd.nq() << ", nv " << kd.nv() << ")\n";
    return 1;
  }
  const std::string out = argv[2];
  kd.rnea().save(out + "/rnea.casadi");
  kd.crba().save(out + "/crba.casadi");
  kd.aba().save(out + "/aba.casadi");
  std::cout << kd.nv() << "\n";
}
