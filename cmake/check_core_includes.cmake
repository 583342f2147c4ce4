# Keeps trpo_core ROS-free: run with cmake -DROOT=<source tree> -P this file (the
# check_core_includes target of CMakeLists.txt), it fails naming the file and the line
# when a file of src/core or include/trpo_ros/core includes anything but
#   - a C++17 standard library header (<vector>, <cmath>, ...);
#   - the POSIX headers of the atomic file write (<fcntl.h>, <sys/stat.h>, <unistd.h>)
#     and zlib's <zlib.h> (CRC-32);
#   - an Eigen header (<Eigen/...>);
#   - a trpo_core header by its full name ("trpo_ros/core/NAME.h", which must exist).
cmake_minimum_required(VERSION 3.10)
set(STANDARD algorithm any array atomic bitset cassert cctype cerrno cfenv cfloat charconv
    chrono cinttypes climits clocale cmath codecvt complex condition_variable csetjmp
    csignal cstdarg cstddef cstdint cstdio cstdlib cstring ctime cuchar cwchar cwctype deque
    exception execution filesystem forward_list fstream functional future initializer_list
    iomanip ios iosfwd iostream istream iterator limits list locale map memory
    memory_resource mutex new numeric optional ostream queue random ratio regex
    scoped_allocator set shared_mutex sstream stack stdexcept streambuf string string_view
    system_error thread tuple type_traits typeindex typeinfo unordered_map unordered_set
    utility valarray variant vector)
set(SYSTEM fcntl.h sys/stat.h unistd.h zlib.h)

file(GLOB_RECURSE files ${ROOT}/src/core/*.cpp ${ROOT}/src/core/*.h ${ROOT}/include/trpo_ros/core/*.h)
foreach(f ${files})
  file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*<([^>]+)>")
      set(header ${CMAKE_MATCH_1})
      if(header IN_LIST STANDARD OR header IN_LIST SYSTEM OR header MATCHES "^Eigen/[A-Za-z]+$")
        continue()
      endif()
    elseif(line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"(trpo_ros/core/[a-z0-9_]+\\.h)\"")
      if(EXISTS ${ROOT}/include/${CMAKE_MATCH_1})
        continue()
      endif()
    endif()
    message(FATAL_ERROR "trpo_core may include only the C++ standard library, Eigen, "
            "fcntl.h, sys/stat.h, unistd.h, zlib.h and trpo_ros/core headers "
            "(cmake/check_core_includes.cmake): ${f}: ${line}")
  endforeach()
endforeach()
