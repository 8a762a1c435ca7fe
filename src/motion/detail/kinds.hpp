#pragma once
// The registration list's entries: each concrete model's source file defines its kinds, so that the
// registry (src/motion/registry.cpp) lists them without knowing any concrete model type.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "lspbd/motion/registry.hpp"

namespace lspbd::detail {

std::vector<ModelKind> lssvm_kinds();      // src/motion/lssvm_model.cpp: position, ds1, ds2
std::vector<ModelKind> stable_ds_kinds();  // src/motion/stable_ds.cpp: prior-ds1, stable-ds1
ModelKind gmr_kind();                      // src/motion/gmr.cpp: gmr
ModelKind stable_ds2_kind();               // src/motion/stable_ds2.cpp: stable-ds2

//! Throws InvalidArgument when only one of sigma and C is set (`kind` names who asks).
void require_sigma_and_C_together(const LearnSettings& s, const std::string& kind);
//! Throws InvalidArgument when `s` asks for a Nystrom approximation, which `kind` does not have.
void reject_approx(const LearnSettings& s, const std::string& kind);

//! The kind a model file's "model" object names: its "kind" key, or for files written before that key, the
//! kind of that learner and model type. Throws InputError prefixed with `where`.
const ModelKind& kind_of_file(const nlohmann::json& model, ModelType type, const std::string& learner,
                              const std::string& where);

}  // namespace lspbd::detail
