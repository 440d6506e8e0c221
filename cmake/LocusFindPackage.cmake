# locus_find_package(<find_package arguments>): find_package(<arguments>
# REQUIRED), and the same call recorded (global property
# LOCUS_FIND_DEPENDENCIES) as a find_dependency() line for the installed
# LocusConfig.cmake, so the package asks for exactly what the build used.
# A package found twice (two folders need it) is recorded once.
macro(locus_find_package)
  find_package(${ARGN} REQUIRED)
  string(REPLACE ";" " " _locus_find_args "${ARGN}")
  get_property(_locus_found GLOBAL PROPERTY LOCUS_FIND_DEPENDENCIES)
  string(FIND "${_locus_found}" "find_dependency(${_locus_find_args})" _locus_at)
  if(_locus_at EQUAL -1)
    set_property(GLOBAL APPEND_STRING PROPERTY LOCUS_FIND_DEPENDENCIES
                 "find_dependency(${_locus_find_args})\n")
  endif()
endmacro()
