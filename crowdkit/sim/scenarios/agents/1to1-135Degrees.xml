<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.0000" y="0.0000" />
		<goal x="5.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="3.5355" y="-3.5355" />
		<goal x="-3.5355" y="3.5355" />
		<Policy id="0" />
	</Agent>
</Agents>
