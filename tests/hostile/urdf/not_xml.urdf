<!-- not_xml.urdf: not XML at all -->
robot name=x500 { link base_link }
<robot name="x500"><link name="a"></robot>
