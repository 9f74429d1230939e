<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 config template for dfc on several hosts (replay, learner and actors spread
  over a cluster). Copy it to every host, then edit the three places marked EDIT:
    1. the network interface dfc traffic goes over (`ip -br addr` lists them),
    2. the Peers list: every host that runs dfc processes (the same list everywhere),
    3. MaxAutoParticipantIndex: more than the dfc processes on the busiest host.
  Give it to dfc as file:///path/to/cyclonedds-cluster.xml (dds::DdsOptions::config_xml_or_uri)
  or through CYCLONEDDS_URI, which dfc reads when it is given no config.

  dfc sets two things itself, after this file (later settings win):
    Discovery/ExternalDomainId  the DDS domain id (dfc's domain option), and
    Discovery/Tag               the run's tag: processes with another tag never see each other.
  Keep <Domain id="any">: each dfc bus creates its own Cyclone domain under a process-local id.

  Firewalls: open UDP 7400 + 250 * domain + 10 + 2 * index and + 11 + 2 * index for the indices
  in use (e.g. domain 0, indices 0..31: UDP 7410-7473) between all hosts.
  Check the network with ddsperf (cyclonedds-tools) before a run, e.g. on two hosts with
    CYCLONEDDS_URI=file://$PWD/cyclonedds-cluster.xml ddsperf pong   and
    CYCLONEDDS_URI=file://$PWD/cyclonedds-cluster.xml ddsperf ping size 4MiB
  (more in docs/multi-host.md, "Checking the network first").
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config
              https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <General>
      <!-- EDIT 1: the interface on the cluster network (not the management one). -->
      <Interfaces>
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <!-- Unicast discovery through the Peers list below works on any network. Where the
           network forwards multicast, "spdp" (multicast discovery, unicast data) needs no
           Peers list, and "true" (what `dfc launch --dds-multicast` sets after this file) sends
           the data by multicast too: one copy of each policy update for all actors instead of
           one per actor (docs/multi-host.md, "Multicast for the weights"). -->
      <AllowMulticast>false</AllowMulticast>
      <!-- The sizes measured on loopback (~1.5 ms for a 4 MiB sample instead of 100+ ms).
           Over Ethernet these datagrams are split into IP fragments (Cyclone's own 14720 B
           default is too); on a network that drops packets, a lost IP fragment costs a whole
           64 KB retransmit: there, try FragmentSize near the MTU (1344B, Cyclone's default, for
           MTU 1500; 8000B with jumbo frames) and compare with ddsperf. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- EDIT 3: indices 0..N per host; one per dfc process (one per bus). -->
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <!-- EDIT 2: every dfc host, by address or name (this host's own entry is harmless). -->
      <Peers>
        <Peer address="10.0.0.11"/>
        <Peer address="10.0.0.12"/>
        <Peer address="10.0.0.13"/>
      </Peers>
      <!-- A host or process that dies is seen gone after 2 s (Cyclone's default: 10 s). On a
           congested network raise it (3-5 s) rather than lose healthy peers. -->
      <LeaseDuration>2s</LeaseDuration>
      <!-- Topics announced on the wire too, so DDS tools (listtopics, the cyclonedds CLI's ls)
           list dfc's topics. -->
      <EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>
    </Discovery>
    <Internal>
      <!-- Room for a whole multi-MB sample in flight: requests 4 MiB, accepts what the kernel
           allows. For more, raise net.core.rmem_max / wmem_max (sysctl) on every host first. -->
      <SocketReceiveBufferSize max="4MiB"/>
      <SocketSendBufferSize max="4MiB"/>
      <!-- A writer pauses when its unacknowledged bytes pass this mark; it must exceed one
           policy sample (Cyclone's 500 kB does not). -->
      <Watermarks>
        <WhcHigh>16MiB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
