// SPDX-License-Identifier: BSD-3-Clause
//
// RDF/XML written in pieces, as SWI-Prolog's rdf_save_header/2,
// rdf_save_subject/3 and rdf_save_footer/1 write it: a header that declares
// the known prefixes, one rdf:Description per subject, and the footer.
#pragma once

#include <string>
#include <string_view>

#include "somkb/base/result.h"
#include "somkb/store/snapshot.h"

namespace somkb::store {

// The XML declaration and the rdf:RDF start tag, declaring rdf, rdfs, owl,
// xsd, knowrob and the prefixes loads recorded; xml:base if `xml_base` is set.
std::string RdfXmlHeader(const Snapshot& snapshot, std::string_view xml_base);
// One rdf:Description of `subject` with its triples in `graph` (kAny: all);
// a property outside the declared prefixes declares its namespace on its
// element. Empty if the subject has no triples there.
Result<std::string> RdfXmlSubject(const Snapshot& snapshot, TermId subject, TermId graph);
// The rdf:RDF end tag.
std::string RdfXmlFooter();

}  // namespace somkb::store
