// The translation unit that builds predyn's precompiled header (see cmake/PredynPrecompiledHeaders.cmake).
