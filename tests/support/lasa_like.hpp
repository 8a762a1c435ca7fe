#pragma once
// Writes a small .mat file in the LASA dataset's structure (a `demos` cell of structs with pos, t, vel, acc)
// from our own synthetic data -- never from the dataset, whose licence forbids copies.
#include <matio.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace lspbd::test {

//! `demos` of 2 x N position matrices along simple curves ending at (0, 0); returns false on failure.
inline bool write_lasa_like(const std::string& path, int demos = 2, int samples = 50) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  if (!mat) return false;
  const char* fields[] = {"pos", "t", "vel", "acc", nullptr};  // NULL-terminated for Mat_VarCreateStruct2
  std::vector<matvar_t*> cells;
  for (int k = 0; k < demos; ++k) {
    Eigen::MatrixXd pos(2, samples), t(1, samples), vel(2, samples), acc(2, samples);
    for (int i = 0; i < samples; ++i) {
      const double s = 1.0 - static_cast<double>(i) / (samples - 1);
      t(0, i) = 0.01 * i;
      pos.col(i) << -100.0 * s * (1 + 0.1 * k), 30.0 * s * s;
    }
    for (int i = 0; i + 1 < samples; ++i) vel.col(i) = (pos.col(i + 1) - pos.col(i)) / 0.01;
    vel.col(samples - 1).setZero();
    for (int i = 0; i + 1 < samples; ++i) acc.col(i) = (vel.col(i + 1) - vel.col(i)) / 0.01;
    acc.col(samples - 1).setZero();
    size_t one[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct2(nullptr, 2, one, fields);
    const Eigen::MatrixXd* parts[] = {&pos, &t, &vel, &acc};
    for (int f = 0; f < 4; ++f) {
      size_t dims[2] = {static_cast<size_t>(parts[f]->rows()), static_cast<size_t>(parts[f]->cols())};
      matvar_t* v = Mat_VarCreate(fields[f], MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(parts[f]->data()),
                                  0);  // copies the data
      Mat_VarSetStructFieldByName(s, fields[f], 0, v);
    }
    cells.push_back(s);
  }
  size_t dims[2] = {1, static_cast<size_t>(demos)};
  matvar_t* cell = Mat_VarCreate("demos", MAT_C_CELL, MAT_T_CELL, 2, dims, cells.data(), 0);
  const int rc = Mat_VarWrite(mat, cell, MAT_COMPRESSION_NONE);
  Mat_VarFree(cell);
  Mat_Close(mat);
  return rc == 0;
}

}  // namespace lspbd::test
