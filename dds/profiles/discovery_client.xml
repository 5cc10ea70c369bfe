<?xml version="1.0" encoding="UTF-8"?>
<!-- Multi-machine discovery without multicast: every process is a client of a Fast DDS discovery
     server. Start the server on one machine (fastdds-tools):
         fastdds discovery -i 0 -l 192.168.1.10 -p 11811
     and point this file's address at it, then:
         affordflow run GRAPH --set ... (with profile: discovery_client.xml on the dds nodes, or
         AFFORDFLOW_DDS_PROFILE=/path/discovery_client.xml)
     The GUID prefix below is the default of `fastdds discovery -i 0`. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="affordflow_discovery_client" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>192.168.1.10</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
