// Writes fuzz/seeds/fuzz_lasa_mat/like.mat: the LASA structure with synthetic data (the dataset itself is
// never copied).
#include "support/lasa_like.hpp"

int main(int argc, char** argv) { return argc == 2 && lspbd::test::write_lasa_like(argv[1], 2, 20) ? 0 : 1; }
