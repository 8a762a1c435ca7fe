<robot name='r'><link name='a'/><link name='tool_tip'/><joint name='j' type='revolute'><parent link='a'/><child link='tool_tip'/><axis xyz='0 0 1'/></joint></robot>
