<?xml version="1.0"?>
<!-- Malformed URDF for robot_model_test: the base link's closing tag is misspelt. -->
<robot name="go2">
  <link name="base">
  </lnk>
</robot>
