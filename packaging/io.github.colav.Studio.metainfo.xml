<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.colav.Studio</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>BSD-3-Clause</project_license>
  <name>colav studio</name>
  <summary>Tune a mobile robot's laser collision avoidance and drive it remotely</summary>
  <developer_name>The colav developers</developer_name>
  <description>
    <p>
      Every cycle, colav plans a mobile robot's motion from its 360° laser scan: the scan
      becomes an occupancy grid in which every hit is an ellipse that grows with the robot's
      speed, A* finds a path that is reused while valid and smoothed away from obstacles, and a
      second search over accelerations picks the fastest command the robot can still brake from.
    </p>
    <p>The studio embeds the planner and a simulator:</p>
    <ul>
      <li>it shows the grid and its ellipses, the path, the smoothed path and the triangle live;</li>
      <li>it has a slider for every parameter, from the security distance to the grid shift;</li>
      <li>it drives a real robot over UDP, with a watchdog and an emergency stop on the robot;</li>
      <li>it records every drive and replays it with other parameters;</li>
      <li>it runs scripted and headless for batches of scenarios.</li>
    </ul>
  </description>
  <launchable type="desktop-id">io.github.colav.Studio.desktop</launchable>
  <provides>
    <binary>colav-studio</binary>
    <binary>colav-sim</binary>
    <binary>colav-robot</binary>
    <binary>colav-bench</binary>
  </provides>
  <categories>
    <category>Science</category>
    <category>Robotics</category>
  </categories>
  <keywords>
    <keyword>robot</keyword>
    <keyword>collision avoidance</keyword>
    <keyword>laser</keyword>
    <keyword>teleoperation</keyword>
  </keywords>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-15">
      <description>
        <p>The first release: the planner, the simulator, the studio, the UDP robot link,
        recordings and replay, and the Debian package.</p>
      </description>
    </release>
  </releases>
</component>
