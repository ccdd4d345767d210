// Each kernel family's dispatch: the table picked for an instruction set is that set's table
// (the RGBE decoder's AVX2 table on AVX-512), and KernelTables::pick calls the right getter.
#include <gtest/gtest.h>

#include "base/kernel_isa.h"
#include "envmap/kernels.h"
#include "key/kernels.h"
#include "rgbe/kernels.h"
#include "tonemap/kernels.h"

namespace hdrcast {
namespace {

// Only the sets this CPU runs: a table of another is built by code compiled for that set.
TEST(KernelDispatch, EveryFamilyPicksTheTableOfTheAskedInstructionSet) {
  for (KernelIsa isa : supported_kernel_isas()) {
    SCOPED_TRACE(std::string(to_string(isa)));
    EXPECT_EQ(key_kernels(isa).isa, isa);
    EXPECT_EQ(tone_kernels(isa).isa, isa);
    EXPECT_EQ(envmap_kernels(isa).isa, isa);
    EXPECT_EQ(rgbe_kernels(isa).isa, isa == KernelIsa::avx512 ? KernelIsa::avx2 : isa);
  }
}

struct Table {
  int id;
};
const Table& first() {
  static const Table t{1};
  return t;
}
const Table& second() {
  static const Table t{2};
  return t;
}
const Table& third() {
  static const Table t{3};
  return t;
}
const Table& fourth() {
  static const Table t{4};
  return t;
}

TEST(KernelDispatch, PickCallsTheGetterOfEachInstructionSet) {
  constexpr KernelTables<Table> tables{first, second, third, fourth};
  EXPECT_EQ(tables.pick(KernelIsa::scalar).id, 1);
  EXPECT_EQ(tables.pick(KernelIsa::sse2).id, 2);
  EXPECT_EQ(tables.pick(KernelIsa::avx2).id, 3);
  EXPECT_EQ(tables.pick(KernelIsa::avx512).id, 4);
}

}  // namespace
}  // namespace hdrcast
