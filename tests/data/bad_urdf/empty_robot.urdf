<robot name="bad"></robot>
