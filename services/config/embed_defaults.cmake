file(READ ${IN} text)
file(WRITE ${OUT} "// Generated from deploy/config/defaults.yaml. Do not edit.\n"
  "namespace aeroact::config { extern const char* const kEmbeddedDefaults; "
  "const char* const kEmbeddedDefaults = R\"aeroact_yaml(${text})aeroact_yaml\"; }\n")
