#pragma once
/// @file numerical_checks.h
/// Helpers shared by the core optimiser tests: central finite differences, random
/// matrices with a fixed seed, and a malloc counter to check "allocates nothing".
/// Include from at most one source file per test binary (it defines malloc).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>

#include <Eigen/Core>

namespace trpo_ros {
namespace testing {

/// Central finite-difference gradient of a scalar function: (f(x + h e_i) - f(x - h e_i)) / 2h.
inline Eigen::VectorXd finiteDifferenceGradient(
    const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 1e-6) {
  Eigen::VectorXd g(x.size());
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    probe(i) = x(i) + h;
    const double up = f(probe);
    probe(i) = x(i) - h;
    const double down = f(probe);
    probe(i) = x(i);
    g(i) = (up - down) / (2.0 * h);
  }
  return g;
}

/// Central finite-difference directional derivative of a matrix-valued function.
inline Eigen::MatrixXd finiteDifferenceDirectional(
    const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::VectorXd& direction, double h = 1e-6) {
  return (f(x + h * direction) - f(x - h * direction)) / (2.0 * h);
}

/// Matrix with entries uniform in [-scale, scale], reproducible from the seed.
inline Eigen::MatrixXd randomMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed,
                                    double scale = 1.0) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = uniform(engine);
  }
  return m;
}

inline Eigen::VectorXd randomVector(Eigen::Index size, std::uint64_t seed, double scale = 1.0) {
  return randomMatrix(size, 1, seed, scale);
}

/// Largest |a - b| relative to max(1, |b|_inf).
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

/// Counts heap allocations (malloc, calloc, realloc and the aligned variants) made by
/// this process between construction and count(): glibc's allocator is interposed
/// below and every call is forwarded to it.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  long count() const;
  std::size_t largest() const;  ///< bytes of the largest allocation counted (0: none)
};

}  // namespace testing
}  // namespace trpo_ros

#if defined(__SANITIZE_ADDRESS__)
#define TRPO_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TRPO_TEST_ASAN 1
#endif
#endif

#ifdef TRPO_TEST_ASAN
// sanitizer/allocator_interface.h (clang's; gcc 12 does not install it).
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

#endif

namespace trpo_ros {
namespace testing {
namespace detail {
inline bool counting = false;
inline long allocations = 0;
inline std::size_t largest = 0;
inline void note(std::size_t bytes) {
  if (!counting) return;
  ++allocations;
  if (bytes > largest) largest = bytes;
}
}  // namespace detail

inline AllocationCounter::AllocationCounter() {
  detail::allocations = 0;
  detail::largest = 0;
  detail::counting = true;
}
inline AllocationCounter::~AllocationCounter() { detail::counting = false; }
inline long AllocationCounter::count() const { return detail::allocations; }
inline std::size_t AllocationCounter::largest() const { return detail::largest; }

}  // namespace testing
}  // namespace trpo_ros

#ifdef TRPO_TEST_ASAN
// Under AddressSanitizer its allocator owns malloc and free (interposing them as below
// would hand it memory it did not allocate): count through its allocation hook.
namespace trpo_ros {
namespace testing {
namespace detail {
inline void onAsanMalloc(const volatile void*, std::size_t bytes) { note(bytes); }
inline void onAsanFree(const volatile void*) {}
inline const int asan_hooks = __sanitizer_install_malloc_and_free_hooks(&onAsanMalloc, &onAsanFree);
}  // namespace detail
}  // namespace testing
}  // namespace trpo_ros
#else
extern "C" {
void* malloc(std::size_t size) noexcept {
  trpo_ros::testing::detail::note(size);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  trpo_ros::testing::detail::note(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  trpo_ros::testing::detail::note(size);
  return __libc_realloc(pointer, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) noexcept {
  trpo_ros::testing::detail::note(size);
  *pointer = __libc_memalign(alignment, size);
  return *pointer == nullptr ? 12 /* ENOMEM */ : 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  trpo_ros::testing::detail::note(size);
  return __libc_memalign(alignment, size);
}
}
#endif
