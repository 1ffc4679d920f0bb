<?xml version="1.0"?>
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
<xacro:property name="l" value="0.2"/>
<link name="a"/>
</robot>
