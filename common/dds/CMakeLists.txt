# dfc_dds: the Cyclone DDS implementation of transport::Bus (dds_bus.h) and its RAII wrappers,
# QoS, config and IDL conversions. The only library that includes dds/dds.h or idl/dfc.h; its
# public header dds_bus.h includes neither, so users of the bus see only common/transport.
# Cyclone and the generated types link PRIVATE (a static library passes them on at link time only).
dfc_add_library(dfc_dds
  SOURCES
    config.cc
    convert.cc
    dds_bus.cc
    entity.cc
    participant.cc
    participants.cc
    qos.cc
  DEPS
    dfc_common
)
target_link_libraries(dfc_dds PRIVATE dfc_idl CycloneDDS::ddsc)
