<robot name='r'><link name='a'/><link name='tool_tip'/><joint name='j' type='fixed'><parent link='tool_tip'/><child link='tool_tip'/></joint></robot>
