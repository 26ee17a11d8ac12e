#pragma once
// The IDL text of every message type, self-contained (the type's file with the files it
// includes ahead of it): what a recording embeds as the type's schema (MCAP encoding "omgidl"),
// so Foxglove and the MCAP readers decode the CDR payloads without our code. Generated from
// idl/*.idl by cmake/msggen.py; the IDL stays the only definition.
#include <string_view>
#include <vector>

namespace aeroact::msg {

struct IdlSchema {
  const char* type;  // DDS type name, e.g. "aeroact_msgs::msg::dds_::ActionChunk_"
  const char* idl;
};

const std::vector<IdlSchema>& idl_schemas();

}  // namespace aeroact::msg
