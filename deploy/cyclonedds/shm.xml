<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on one host with iceoryx shared memory: the loopback settings plus <SharedMemory>. Needs a running
     RouDi (iox-roudi, started with shm-roudi.toml: its memory pools must hold a raw 1080p BGR8 frame) before the
     first participant is created; the processes and RouDi must share /tmp and /dev/shm and run as the same user.
     Cyclone 0.10 only takes the shared-memory path for keep-last, volatile or transient-local, automatic-liveliness
     endpoints in the default or one fixed partition; other endpoints (usvt's lockstep profile is keep-all) and
     peers on other hosts stay on the UDP path of the settings below. -->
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
    <SharedMemory>
      <Enable>true</Enable>
      <LogLevel>warn</LogLevel>
    </SharedMemory>
    <Internal>
      <SocketReceiveBufferSize min="default"/>
      <Watermarks>
        <WhcHigh>4MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
