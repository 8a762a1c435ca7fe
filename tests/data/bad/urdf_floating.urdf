<robot name='r'><link name='a'/><link name='tool_tip'/><joint name='j' type='floating'><parent link='a'/><child link='tool_tip'/></joint></robot>
