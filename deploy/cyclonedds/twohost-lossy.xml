<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a boat and a shore station on one link, with packet loss injected by Cyclone itself: the
     Xavier configuration (unicast discovery, multicast off) with the other side's address as the peer and
     Internal/Test/XmitLossiness, which drops that many per mille of the packets this process sends (to every
     destination, local peers included). Used by the two-host test (tests/integration/netns); on a desk, e.g.
       USVT_PEER_ADDRESS=10.0.0.2 USVT_XMIT_LOSS_PERMILLE=50 CYCLONEDDS_URI=file://$PWD/twohost-lossy.xml ...
     USVT_PEER_ADDRESS: the other host; USVT_XMIT_LOSS_PERMILLE: 0 (default) to 1000. -->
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
        <Peer Address="${USVT_PEER_ADDRESS:-localhost}"/>
      </Peers>
      <EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>
      <!-- A participant announcement lost on the link is repeated after this long (default 30 s) -->
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
      <Test>
        <XmitLossiness>${USVT_XMIT_LOSS_PERMILLE:-0}</XmitLossiness>
      </Test>
    </Internal>
  </Domain>
</CycloneDDS>
