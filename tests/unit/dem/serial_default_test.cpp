// The DEM unit tests run on one thread unless OMP_NUM_THREADS is set. Results do not depend on
// the thread count (neighbour_test.cpp checks 1, 2 and 3 threads bit for bit), and for the small
// systems used here OpenMP fork/join on a busy machine costs far more than the work itself.
#include <gtest/gtest.h>

#include <cstdlib>
#include <omp.h>

namespace {

class SerialByDefault : public ::testing::Environment {
  public:
    void SetUp() override {
        if (std::getenv("OMP_NUM_THREADS") == nullptr)
            omp_set_num_threads(1);
    }
};

const ::testing::Environment* const serial_by_default =
    ::testing::AddGlobalTestEnvironment(new SerialByDefault);

} // namespace
