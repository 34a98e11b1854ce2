# quadzip._quadzip, the Python extension (over the public API: quadzip::quadzip, quadzip::io).
# Built by scripts/build_python.sh and by python/setup.py (pip), both with QZ_BUILD_PYTHON=ON.
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_quadzip src/module.cpp)
target_link_libraries(_quadzip PRIVATE quadzip::quadzip quadzip::io)
target_compile_options(_quadzip PRIVATE ${QZ_WARNINGS})
