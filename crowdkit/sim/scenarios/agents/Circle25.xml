<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="8.0000" y="0.0135" />
		<goal x="-8.0000" y="-0.0135" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.7493" y="1.9871" />
		<goal x="-7.7493" y="-1.9871" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.0153" y="3.8452" />
		<goal x="-7.0153" y="-3.8452" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5.8208" y="5.4880" />
		<goal x="-5.8208" y="-5.4880" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.2961" y="6.7486" />
		<goal x="-4.2961" y="-6.7486" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.4731" y="7.6081" />
		<goal x="-2.4731" y="-7.6081" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.4897" y="7.9850" />
		<goal x="-0.4897" y="-7.9850" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.4836" y="7.8612" />
		<goal x="1.4836" y="-7.8612" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-3.4138" y="7.2350" />
		<goal x="3.4138" y="-7.2350" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.1029" y="6.1612" />
		<goal x="5.1029" y="-6.1612" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-6.4636" y="4.7140" />
		<goal x="6.4636" y="-4.7140" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.4436" y="2.9313" />
		<goal x="7.4436" y="-2.9313" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.9363" y="1.0077" />
		<goal x="7.9363" y="-1.0077" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.9379" y="-0.9948" />
		<goal x="7.9379" y="0.9948" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.4324" y="-2.9595" />
		<goal x="7.4324" y="2.9595" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-6.4797" y="-4.6918" />
		<goal x="6.4797" y="4.6918" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.0982" y="-6.1651" />
		<goal x="5.0982" y="6.1651" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-3.3965" y="-7.2432" />
		<goal x="3.3965" y="7.2432" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.5148" y="-7.8553" />
		<goal x="1.5148" y="7.8553" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.5128" y="-7.9835" />
		<goal x="-0.5128" y="7.9835" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.4740" y="-7.6078" />
		<goal x="-2.4740" y="7.6078" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.2755" y="-6.7617" />
		<goal x="-4.2755" y="6.7617" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5.8424" y="-5.4650" />
		<goal x="-5.8424" y="5.4650" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.0068" y="-3.8607" />
		<goal x="-7.0068" y="3.8607" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.7473" y="-1.9948" />
		<goal x="-7.7473" y="1.9948" />
		<Policy id="0" />
	</Agent>
</Agents>
