# owned by the render work; filled in as it lands
