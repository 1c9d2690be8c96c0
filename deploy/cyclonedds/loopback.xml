<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on one host: loopback only, no multicast, unicast discovery to 127.0.0.1, room for 50 processes.
     Used by the tests (each with its own domain id) and by a pipeline run on a desk. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
      <EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default"/>
      <!-- A lockstep writer goes idle while it waits for credit. A reader that matched the writer just after
           the first samples went out only gets them after the writer's next heartbeat, whose interval backs
           off to 8 s by default. 100 ms bounds that stall. -->
      <HeartbeatInterval max="100 ms">50 ms</HeartbeatInterval>
      <Watermarks>
        <WhcHigh>4MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
