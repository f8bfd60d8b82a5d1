// Coin3D's reading of a VRML97 file, for comparison with `gebaar avatar info` in
// `cargo bench -p gebaar --bench commands` (which builds it when Debian's libcoin-dev is
// installed: c++ -O2 coin_read.cpp -lCoin).  Written by the Gebaar authors; it only calls
// Coin's public API: SoDB::readAll parses the whole file into a scene graph (it computes
// no normals, which Gebaar's loader does).
#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/nodes/SoSeparator.h>
#include <cstdio>

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: coin_read FILE.wrl\n");
    return 2;
  }
  SoDB::init();
  SoInput in;
  if (!in.openFile(argv[1])) {
    return 1;
  }
  SoSeparator *root = SoDB::readAll(&in);
  if (root == nullptr) {
    std::fprintf(stderr, "%s: Coin could not read it\n", argv[1]);
    return 1;
  }
  root->ref();
  std::printf("%d top-level nodes\n", root->getNumChildren());
  root->unref();
  return 0;
}
