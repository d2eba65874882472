find_package(embree 3 REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
posecast_module(renderer DEPS posecast::core PRIVATE_DEPS embree PkgConfig::OSMESA)
