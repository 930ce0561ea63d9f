// Reads a .bt file with OctoMap itself and prints its resolution, node count and free
// and occupied voxel counts (leaves weighted by their size), for tests/tests/world_fixture.rs.
#include <octomap/octomap.h>
#include <iostream>
int main(int argc, char** argv) {
  octomap::OcTree tree(0.1);
  if (!tree.readBinary(argv[1])) { std::cerr << "read failed\n"; return 1; }
  unsigned long long free_v = 0, occ_v = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    unsigned long long n = 1ULL << (3 * (16 - it.getDepth()));
    if (tree.isNodeOccupied(*it)) occ_v += n; else free_v += n;
  }
  std::cout << "res " << tree.getResolution() << " nodes " << tree.size() << " free " << free_v << " occupied " << occ_v << "\n";
  return 0;
}
