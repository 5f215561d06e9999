// HDF5 helpers: RAII handles close what they own, attributes round-trip with the intended file
// types, strings are fixed-length, row I/O selects the right hyperslab, errors carry HDF5's reason.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace h5 = gadfly::io::h5;

namespace {
// Each rank works on its own file.
std::string rank_file(const std::string& tag) {
  gadfly::mpi::Communicator comm;
  return "/tmp/gadfly_h5_" + std::to_string(getpid()) + "_" + std::to_string(comm.rank()) + "_" +
         tag + ".hdf5";
}
}  // namespace

TEST(Hdf5Helpers, HandlesCloseWhatTheyOwn) {
  const std::string path = rank_file("raii");
  {
    h5::H5Handle f = h5::create_file(path);
    h5::H5Handle g = h5::create_group(f.get(), "G");
    h5::H5Handle moved = std::move(g);
    EXPECT_FALSE(g.valid());
    EXPECT_TRUE(moved.valid());
    EXPECT_EQ(H5Fget_obj_count(f.get(), H5F_OBJ_GROUP), 1);
    moved.reset();
    EXPECT_EQ(H5Fget_obj_count(f.get(), H5F_OBJ_GROUP), 0);
  }
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "no HDF5 object left open";
  std::remove(path.c_str());
}

TEST(Hdf5Helpers, AttributesRoundTripWithTheirTypes) {
  const std::string path = rank_file("attr");
  {
    h5::H5Handle f = h5::create_file(path);
    const hid_t r = f.get();
    h5::write_attribute(r, "d", 0.1);
    h5::write_attribute(r, "i", 42);
    h5::write_attribute(r, "l", 1LL << 40);
    h5::write_attribute(r, "v", std::vector<double>{1, 2, 3});
    h5::write_attribute_string(r, "s", "hello");
    h5::write_attribute_string(r, "empty", "");
    h5::write_attribute(r, "d", 0.2);  // rewriting replaces
    EXPECT_EQ(h5::read_attribute_doubles(r, "d"), std::vector<double>{0.2});
    EXPECT_EQ(h5::read_attribute_int64(r, "i"), std::vector<long long>{42});
    EXPECT_EQ(h5::read_attribute_int64(r, "l"), std::vector<long long>{1LL << 40});
    EXPECT_EQ(h5::read_attribute_doubles(r, "v"), (std::vector<double>{1, 2, 3}));
    EXPECT_EQ(h5::read_attribute_string(r, "s"), "hello");
    EXPECT_EQ(h5::read_attribute_string(r, "empty"), "");
    h5::ObjectShape s = h5::attribute_shape(r, "i");
    EXPECT_EQ(s.type_class, H5T_INTEGER);
    EXPECT_EQ(s.type_size, 4u);
    EXPECT_TRUE(s.dims.empty());
    s = h5::attribute_shape(r, "empty");
    EXPECT_EQ(s.type_class, H5T_STRING);
    EXPECT_GE(s.type_size, 1u);
    EXPECT_THROW(h5::read_attribute_int64(r, "d"), h5::H5Error);
    EXPECT_THROW(h5::read_attribute_string(r, "d"), h5::H5Error);
    EXPECT_THROW(h5::read_attribute_doubles(r, "missing"), h5::H5Error);
    EXPECT_FALSE(h5::has_attribute(r, "missing"));
    EXPECT_FALSE(h5::has_object(r, "A/B/C"));
  }
  std::remove(path.c_str());
}

TEST(Hdf5Helpers, RowsGoToTheirHyperslab) {
  const std::string path = rank_file("rows");
  {
    h5::H5Handle f = h5::create_file(path);
    h5::H5Handle d = h5::create_dataset(f.get(), "x", H5T_IEEE_F64LE, 5, 3);
    std::vector<double> a{1, 2, 3, 4, 5, 6}, b{7, 8, 9, 10, 11, 12, 13, 14, 15};
    h5::write_rows(d.get(), H5T_NATIVE_DOUBLE, b.data(), 2, 3, 3);
    h5::write_rows(d.get(), H5T_NATIVE_DOUBLE, a.data(), 0, 2, 3);
    std::vector<double> all(15);
    h5::read_rows(d.get(), H5T_NATIVE_DOUBLE, all.data(), 0, 5, 3);
    for (int i = 0; i < 15; ++i) EXPECT_EQ(all[i], i + 1);
    std::vector<float> mid(3);
    h5::read_rows(d.get(), H5T_NATIVE_FLOAT, mid.data(), 3, 1, 3);  // converted on read
    EXPECT_EQ(mid, (std::vector<float>{10, 11, 12}));
    EXPECT_EQ(h5::dataset_shape(d.get()).dims, (std::vector<hsize_t>{5, 3}));
  }
  std::remove(path.c_str());
}

TEST(Hdf5Helpers, ErrorsQuoteHdf5AndTextFilesAreNotHdf5) {
  const std::string path = rank_file("text");
  std::ofstream(path) << "plain text";
  EXPECT_FALSE(h5::is_hdf5_file(path));
  EXPECT_FALSE(h5::is_hdf5_file(path + ".absent"));
  try {
    h5::open_file(path, false);
    ADD_FAILURE() << "opened a text file";
  } catch (const h5::H5Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("HDF5:"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}
