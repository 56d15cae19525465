// The entry point every fuzz target defines (libFuzzer's): one input, any bytes. A target
// returns 0; bad input must end in InputError (caught inside), anything else escaping or a
// crash is a finding. Built twice: with libFuzzer (CA_FUZZ, clang) and with replay_main.cpp
// (every build), which CTest runs over the committed corpus and crashes.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
