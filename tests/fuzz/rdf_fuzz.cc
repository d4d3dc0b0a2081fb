// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: the N-Triples reader, or the Turtle or RDF/XML loader
// (SOMKB_FUZZ_RDF_FORMAT picks which), on arbitrary bytes. Any input must
// give a report or an error status, never a crash, a hang or a leak.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "somkb/store/rdf_io.h"
#include "somkb/store/write_batch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace somkb::store;
  LoadOptions o;
  o.format = RdfFormat::SOMKB_FUZZ_RDF_FORMAT;
  o.base_iri = "http://fuzz.example/base";
  WriteBatch batch;
  auto r = ParseRdfString(std::string_view(reinterpret_cast<const char*>(data), size), "<fuzz>", o,
                          &batch);
  (void)r;
  return 0;
}
