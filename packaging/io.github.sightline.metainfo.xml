<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.sightline</id>
  <name>Sightline</name>
  <summary>Monocular-camera obstacle avoidance workbench for small indoor robots</summary>
  <metadata_license>CC0-1.0</metadata_license>
  <description>
    <p>Sightline decides per pixel what is floor and what is obstacle in one camera's view, turns
    obstacle contacts into range and bearing, builds a bird's-eye map and a virtual force field,
    and drives the robot by hand, assisted, or autonomously. It includes a simulator.</p>
  </description>
  <launchable type="desktop-id">sightline.desktop</launchable>
  <categories><category>Science</category><category>Robotics</category></categories>
</component>
