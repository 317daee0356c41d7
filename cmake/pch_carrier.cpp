// Carrier translation unit of the precompiled-header targets (CMakeLists.txt): the header is
// compiled once here and reused by the targets that include it.
