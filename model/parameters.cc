#include "model/parameters.h"

#include <stdexcept>

namespace sgad {

std::vector<int64_t> TensorSpec::shape() const {
  if (is_vector) return {rows};
  return {rows, cols};
}

int ParameterLayout::AddMatrix(const std::string& name, int rows, int cols) {
  return Add(TensorSpec{name, rows, cols, false, 0});
}

int ParameterLayout::AddVector(const std::string& name, int n) {
  return Add(TensorSpec{name, n, 1, true, 0});
}

int ParameterLayout::Add(TensorSpec spec) {
  if (spec.rows < 0 || spec.cols < 0) {
    throw std::invalid_argument("ParameterLayout: negative shape for " + spec.name);
  }
  for (const TensorSpec& t : tensors_) {
    if (t.name == spec.name) throw std::invalid_argument("ParameterLayout: duplicate " + spec.name);
  }
  spec.offset = size_;
  size_ += spec.size();
  tensors_.push_back(std::move(spec));
  return static_cast<int>(tensors_.size()) - 1;
}

}  // namespace sgad
