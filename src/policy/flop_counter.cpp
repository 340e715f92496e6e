#include "policy/flop_counter.h"

#include <cstring>
#include <stdexcept>

namespace lookat::policy {
namespace {

std::atomic<double> counted{0};
std::atomic<bool> alive{false};

double product(c10::IntArrayRef sizes, size_t from) {
  double p = 1;
  for (size_t i = from; i < sizes.size(); ++i) p *= static_cast<double>(sizes[i]);
  return p;
}

// One forward convolution's multiply-adds x 2: each weight meets every output
// position (every input position of a transposed convolution) of every sample.
// positions: the sizes whose spatial extent that is (batch and channels first).
double convolution_flops(c10::IntArrayRef weight, c10::IntArrayRef positions) {
  return 2.0 * static_cast<double>(positions[0]) * product(weight, 0) * product(positions, 2);
}

std::vector<int64_t> convolution_output(c10::IntArrayRef input, c10::IntArrayRef weight, c10::IntArrayRef stride,
                                        c10::IntArrayRef padding, c10::IntArrayRef dilation) {
  std::vector<int64_t> out = {input[0], weight[0]};
  for (size_t d = 2; d < input.size(); ++d) {
    const size_t i = d - 2;
    const int64_t s = stride.size() > i ? stride[i] : stride[0], p = padding.size() > i ? padding[i] : padding[0];
    const int64_t dl = dilation.size() > i ? dilation[i] : dilation[0];
    out.push_back((input[d] + 2 * p - dl * (weight[d] - 1) - 1) / s + 1);
  }
  return out;
}

double flops_of(const at::RecordFunction& fn) {
  const char* name = fn.name();
  const auto inputs = fn.inputs();
  const auto sizes = [&](size_t i) { return inputs[i].toTensor().sizes(); };
  if (std::strcmp(name, "aten::convolution") == 0 && inputs.size() >= 9) {
    const bool transposed = inputs[6].toBool();
    if (transposed) return convolution_flops(sizes(1), sizes(0));
    const std::vector<int64_t> out =
        convolution_output(sizes(0), sizes(1), inputs[3].toIntList().vec(), inputs[4].toIntList().vec(),
                           inputs[5].toIntList().vec());
    return convolution_flops(sizes(1), out);
  }
  if (std::strcmp(name, "aten::convolution_backward") == 0 && inputs.size() >= 11) {
    // grad_output, input, weight, ..., transposed (7), ..., output_mask (10):
    // the input's and the weight's gradients each cost a forward.
    const bool transposed = inputs[7].toBool();
    const c10::List<bool> mask = inputs[10].toBoolList();
    const double forward = convolution_flops(sizes(2), transposed ? sizes(1) : sizes(0));
    return forward * (static_cast<int>(mask.get(0)) + static_cast<int>(mask.get(1)));
  }
  if (std::strcmp(name, "aten::mm") == 0 && inputs.size() >= 2) {
    return 2.0 * sizes(0)[0] * sizes(0)[1] * sizes(1)[1];
  }
  if (std::strcmp(name, "aten::addmm") == 0 && inputs.size() >= 3) {
    return 2.0 * sizes(1)[0] * sizes(1)[1] * sizes(2)[1];
  }
  if (std::strcmp(name, "aten::bmm") == 0 && inputs.size() >= 2) {
    return 2.0 * sizes(0)[0] * sizes(0)[1] * sizes(0)[2] * sizes(1)[2];
  }
  return 0;
}

std::unique_ptr<at::ObserverContext> on_op(const at::RecordFunction& fn) {
  try {
    const double flops = flops_of(fn);
    if (flops > 0) counted.fetch_add(flops);
  } catch (const c10::Error&) {
    // An overload whose inputs are not the shapes above (none in our
    // networks) is left uncounted rather than failing the op.
  }
  return nullptr;
}

}  // namespace

FlopCounter::FlopCounter() {
  if (alive.exchange(true)) throw std::logic_error("one FlopCounter at a time");
  counted = 0;
  handle_ = at::addGlobalCallback(at::RecordFunctionCallback(&on_op).needsInputs(true).scopes({at::RecordScope::FUNCTION}));
}

FlopCounter::~FlopCounter() {
  at::removeCallback(handle_);
  alive = false;
}

double FlopCounter::take() { return counted.exchange(0); }

}  // namespace lookat::policy
