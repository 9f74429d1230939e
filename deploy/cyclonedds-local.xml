<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 config for dfc on one host: every process talks over loopback only.
  Give it to dfc as file:///path/to/cyclonedds-local.xml (dds::DdsOptions::config_xml_or_uri)
  or through CYCLONEDDS_URI, which dfc reads when it is given no config.
  It is the document common/dds/config.h's LocalConfigXml() builds, with comments.

  dfc sets two things itself, after this file (later settings win):
    Discovery/ExternalDomainId  the DDS domain id (dfc's domain option), and
    Discovery/Tag               the run's tag: processes with another tag never see each other.
  Keep <Domain id="any">: each dfc bus creates its own Cyclone domain under a process-local id, so
  a config for one numbered domain would be skipped (dfc refuses it with a message).

  Why each setting (measured on loopback, docs/architecture.md, "Cyclone DDS settings"):
  with Cyclone's defaults a 3-4 MB policy sample takes 100+ ms (fragments overrun the socket
  receive buffer and are retransmitted); with the sizes below it takes ~1.5 ms.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config
              https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <General>
      <!-- Loopback only: nothing leaves this host. -->
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <!-- Linux loopback has no multicast (enabling it needs root): discovery is unicast. -->
      <AllowMulticast>false</AllowMulticast>
      <!-- Loopback's MTU is 64 KiB: one datagram per 64 KB fragment instead of Cyclone's
           14720 B messages of 1344 B fragments (50x fewer packets for a policy sample). -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <!-- Unicast discovery needs a participant index per Cyclone domain instance (one per dfc
           process, or per bus when one process makes several): Cyclone offers the indices below
           this maximum (0..30 here, measured) and discovery pings the ports of each. Raise it above the number of dfc processes on this
           host ("Failed to find a free participant index" means it is too small). -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- A process killed with SIGKILL is seen gone after 2 s (Cyclone's default: 10 s). -->
      <LeaseDuration>2s</LeaseDuration>
      <!-- Topics announced on the wire too, so DDS tools (listtopics, the cyclonedds CLI's ls)
           list dfc's topics. -->
      <EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>
    </Discovery>
    <Internal>
      <!-- Room for a whole multi-MB sample in flight. max= requests 4 MiB and accepts what the
           kernel allows (net.core.rmem_max / wmem_max); min= would refuse to start instead. -->
      <SocketReceiveBufferSize max="4MiB"/>
      <SocketSendBufferSize max="4MiB"/>
      <!-- A writer pauses when its unacknowledged bytes pass this mark; Cyclone's 500 kB is
           below one policy sample. 16 MiB also holds ~230 transition batches of 256 rows. -->
      <Watermarks>
        <WhcHigh>16MiB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
