// The network presets of the virtual cluster.
#include "sortboth/error.hpp"
#include "sortboth/virtual_cluster.hpp"

namespace sb {

NetworkModel NetworkModel::preset(const std::string& name) {
  // The dissertation's class of test bed: Myrinet-class links inside a cluster, 100 Mbit
  // Ethernet between clusters and to the display.
  if (name == "2004") return {"2004", LinkModel{1e9, 0.05}, LinkModel{100e6, 1.0}};
  // A current machine room: 25 GbE inside a rack, 1 GbE between sites and to the viewer.
  if (name == "modern") return {"modern", LinkModel{25e9, 0.005}, LinkModel{1e9, 0.5}};
  throw Error(ErrorCode::InvalidArgument, "unknown network preset '" + name + "' (2004, modern)");
}

}  // namespace sb
