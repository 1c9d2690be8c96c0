<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on the boat's Xavier: the pipeline's processes on the boat plus a shore station reached by
     unicast (set USVT_SHORE_ADDRESS in /etc/usvt/usvt.env; the boat's own address is auto-detected).
     Large socket buffers so 1080p JPEG frames (~400 kB, fragmented) are not dropped by the kernel:
     set net.core.rmem_max/wmem_max to at least 8 MiB (deploy/sysctl/90-usvt.conf). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="localhost"/>
        <Peer Address="${USVT_SHORE_ADDRESS:-localhost}"/>
      </Peers>
      <EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="8MiB"/>
      <SocketSendBufferSize min="2MiB"/>
      <!-- Bounds the wait of a late-matching reader for a lockstep replay's first samples (docs/ingest.md). -->
      <HeartbeatInterval max="100 ms">50 ms</HeartbeatInterval>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
