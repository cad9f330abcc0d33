# owned by the service work; filled in as it lands
