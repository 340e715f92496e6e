#include "policy/data_parallel.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>
#include <stdexcept>

namespace lookat::policy {
namespace {

// Flat buckets of about this many bytes: few enough collectives per step to
// amortise their latency, small enough not to double the memory of big models.
constexpr long kBucketBytes = 25L << 20;

// A rank waits this long for the others (rank 0 writes a checkpoint while they
// wait at the next step); then a lost rank is an error, not a hang.
constexpr auto kCollectiveTimeout = std::chrono::minutes(10);

std::shared_ptr<::gloo::transport::Device> gloo_device(const Ranks& r) {
  if (const char* name = std::getenv("GLOO_SOCKET_IFNAME")) {
    return c10d::ProcessGroupGloo::createDeviceForInterface(name);
  }
  // Ranks on one machine talk over the loopback: no name lookup can fail.
  if (r.master_addr == "127.0.0.1" || r.master_addr == "localhost") {
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  }
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

void all_reduce_sum(c10d::ProcessGroup& group, torch::Tensor& flat) {
  std::vector<torch::Tensor> tensors{flat};
  group.allreduce(tensors)->wait();
}

}  // namespace

DataParallel::DataParallel(const Ranks& ranks) : ranks_(ranks) {
  if (!ranks_.distributed()) return;
  c10d::TCPStoreOptions store_options;
  store_options.port = ranks_.master_port;
  store_options.isServer = ranks_.rank == 0;
  store_options.numWorkers = ranks_.world_size;
  store_options.timeout = std::chrono::duration_cast<std::chrono::milliseconds>(kCollectiveTimeout);
  c10::intrusive_ptr<c10d::Store> store;
  try {
    store = c10::make_intrusive<c10d::TCPStore>(ranks_.master_addr, store_options);
  } catch (const std::exception& e) {
    throw std::runtime_error("rank " + std::to_string(ranks_.rank) + " could not reach the rendezvous at " +
                             ranks_.master_addr + ":" + std::to_string(ranks_.master_port) +
                             " (is MASTER_PORT free on rank 0's host?): " + e.what());
  }
  auto options = c10d::ProcessGroupGloo::Options::create(
      std::chrono::duration_cast<std::chrono::milliseconds>(kCollectiveTimeout));
  options->devices.push_back(gloo_device(ranks_));
  group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store, ranks_.rank, ranks_.world_size, options);
}

DataParallel::~DataParallel() = default;

void DataParallel::broadcast(const std::vector<torch::Tensor>& tensors) {
  if (!group_) return;
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& t : tensors) {
    std::vector<torch::Tensor> one{t.data()};
    group_->broadcast(one)->wait();
  }
}

void DataParallel::reduce_gradients(const std::vector<torch::Tensor>& parameters, double weight) {
  if (!group_) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> bucket;
  long bytes = 0;
  const auto flush = [&] {
    if (bucket.empty()) return;
    std::vector<torch::Tensor> flat_parts;
    for (const torch::Tensor& g : bucket) flat_parts.push_back(g.reshape({-1}));
    torch::Tensor flat = torch::cat(flat_parts).mul_(weight);
    all_reduce_sum(*group_, flat);
    long offset = 0;
    for (torch::Tensor& g : bucket) {
      g.copy_(flat.narrow(0, offset, g.numel()).view_as(g));
      offset += g.numel();
    }
    bucket.clear();
    bytes = 0;
  };
  for (const torch::Tensor& p : parameters) {
    if (!p.grad().defined()) {
      throw std::logic_error("a parameter has no gradient: every rank must use every parameter");
    }
    bucket.push_back(p.mutable_grad());
    bytes += p.numel() * static_cast<long>(p.element_size());
    if (bytes >= kBucketBytes) flush();
  }
  flush();
}

double DataParallel::sum(double value) {
  if (!group_) return value;
  torch::Tensor t = torch::full({1}, value, torch::kDouble);
  all_reduce_sum(*group_, t);
  return t.item<double>();
}

bool DataParallel::any(bool value) { return sum(value ? 1.0 : 0.0) > 0.5; }

}  // namespace lookat::policy
